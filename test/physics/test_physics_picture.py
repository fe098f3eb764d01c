# Copyright 2026 The inverse_dynamics Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""The README's physics picture is drawn by scripts/physics_picture.py from the runs it shows."""

from pathlib import Path
import re
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip('mujoco')
matplotlib_image = pytest.importorskip('matplotlib.image')

ROOT = Path(__file__).resolve().parents[2]
PICTURE = ROOT / 'doc' / 'physics.png'


def test_the_picture_is_drawn_from_the_runs_and_shows_what_it_says(tmp_path):
    output = tmp_path / 'physics.png'
    result = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'physics_picture.py'),
                             str(output)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    falls, drift = map(float, re.search(r'falls (\S+) rad without efforts, drifts (\S+) rad',
                                        result.stdout).groups())
    alone, with_feed_forward = map(float, re.search(
        r'PD tracking error: (\S+) rad alone, (\S+) rad with', result.stdout).groups())
    assert falls > 1.0 and drift <= 1e-9
    assert alone >= 100.0 * with_feed_forward
    made, committed = matplotlib_image.imread(output), matplotlib_image.imread(PICTURE)
    assert made.shape == committed.shape, 'doc/physics.png is out of date: run the script'
    assert (np.abs(made - committed).max(axis=2) > 0.05).mean() < 1e-3, \
        'doc/physics.png is out of date: run python scripts/physics_picture.py'
    assert PICTURE.stat().st_size < 160_000
