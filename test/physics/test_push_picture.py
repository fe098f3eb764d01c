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

"""doc/external_torques.png is drawn by scripts/draw_push.py from the run it shows."""

from pathlib import Path
import re
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip('mujoco')
matplotlib_image = pytest.importorskip('matplotlib.image')

ROOT = Path(__file__).resolve().parents[2]
PICTURE = ROOT / 'doc' / 'external_torques.png'
PAGE = ROOT / 'doc' / 'external_torques.md'


def test_the_push_picture_is_drawn_from_the_run_and_the_page_quotes_its_figures(tmp_path):
    output = tmp_path / 'external_torques.png'
    result = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'draw_push.py'),
                             str(output)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    floors = {float(gain): float(value) for gain, value in re.findall(
        r'floor at K = (\S+) 1/s: largest \|r\| (\S+) N m', result.stdout)}
    assert sorted(floors) == [20.0, 50.0, 100.0]
    assert floors[20.0] < floors[50.0] < floors[100.0]  # a faster observer is noisier
    delay, mean_error, force_error = map(float, re.search(
        r'detected after (\S+) ms at 3 x the floor .*within (\S+) N m of J\^T F; mean wrench '
        r'within (\S+) of the push', result.stdout).groups())
    assert delay <= 20.0
    assert mean_error <= 0.02 * 6.0  # 2 % of the largest J^T F (6.1 N m)
    assert force_error <= 0.02 * 10.0
    # The page quotes what the run printed.
    text = PAGE.read_text()
    for gain in (20, 50, 100):
        assert f'{floors[float(gain)]:.3g} N m' in text, gain
    assert f'{delay:.0f} ms' in text
    made, committed = matplotlib_image.imread(output), matplotlib_image.imread(PICTURE)
    assert made.shape == committed.shape, 'doc/external_torques.png is out of date'
    assert (np.abs(made - committed).max(axis=2) > 0.05).mean() < 1e-3, \
        'doc/external_torques.png is out of date: run python scripts/draw_push.py'
    assert PICTURE.stat().st_size < 200_000
