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

"""doc/frames.png: scripts/draw_frames.py draws it again, the same, from the shipped robot."""

import importlib.util
import subprocess
import sys

from inverse_dynamics import load_model, model_from_parameters, model_to_parameters
import numpy as np
import pytest
from support import CONFIG, ROOT

SCRIPT = ROOT / 'scripts' / 'draw_frames.py'
COMMITTED = ROOT / 'doc' / 'frames.png'


def _script():
    specification = importlib.util.spec_from_file_location('draw_frames', SCRIPT)
    module = importlib.util.module_from_spec(specification)
    specification.loader.exec_module(module)
    return module


def test_the_script_draws_the_committed_picture(tmp_path):
    import matplotlib.image

    output = tmp_path / 'frames.png'
    result = subprocess.run([sys.executable, str(SCRIPT), str(output)], capture_output=True,
                            text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert result.stdout == f'wrote {output}\n'
    made = matplotlib.image.imread(output)
    committed = matplotlib.image.imread(COMMITTED)
    assert made.shape == committed.shape == (1060, 1100, 4)
    assert (np.abs(made - committed).max(axis=2) > 0.05).mean() < 1e-3
    # Not blank: lines and text cover a few per cent of it, in colours as well as black.
    inked = made[..., :3].min(axis=2) < 0.9
    assert 0.02 < inked.mean() < 0.3
    assert (np.ptp(made[..., :3], axis=2) > 0.3).mean() > 1e-3
    assert COMMITTED.stat().st_size < 200_000


def test_the_symbols_are_read_from_the_file_and_checked_against_it():
    module = _script()
    keys, values = module.symbols(load_model(CONFIG / 'seed_robot.yaml'))
    assert values == {'a1': 0.1, 'd1': 0.6, 'a2': 0.4, 'b1': 0.35, 'b2': 0.2, 'b4z': 0.1,
                      'b5z': 0.1, 'b6z': 0.1}
    assert keys[('joint2', 'origin_xyz')][0] == '[a1, 0, d1]'
    assert keys[('joint6', 'com')][0] == '[0, 0, \N{MINUS SIGN}b6z]'
    # A file that no longer has the document's layout is refused, not drawn wrong.
    parameters = model_to_parameters(load_model(CONFIG / 'seed_robot.yaml'))
    parameters['joint4']['origin_xyz'] = [0.0, 0.05, 0.0]
    with pytest.raises(ValueError, match=r'joint4\.origin_xyz: the drawing expects \[0, 0, 0\]'):
        module.symbols(model_from_parameters(parameters, 'moved.yaml'))
