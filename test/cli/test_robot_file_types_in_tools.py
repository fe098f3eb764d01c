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

"""
The tools that read a robot file say what :func:`load_model` says of a wrong type, in one line.

A representative part of the type table (test/wrong_types.py; all of it goes through
load_model in test/files) runs through each tool's main in this process, and a few cases
through the installed programs: exit 1, one line naming the key, no traceback.
"""

import math
import subprocess

from inverse_dynamics import ConfigError, load_model
from inverse_dynamics.tools import compute_torques, identify_dynamics, torque_profile
import pytest
from support import console_script
from wrong_types import expected_message, QOS, robot_file

CASES = [
    ('joints', 6), ('joints', True), ('joints', -1), ('joints', math.nan),
    ('joints', [['shoulder'], ['elbow']]), ('gravity', 'abc'), ('shoulder.axis', 6),
    ('shoulder.mass', [1.0]), ('shoulder.mass', 1e308), ('shoulder.inertia', 5),
    ('shoulder.inertia.izz', 'abc'), ('shoulder.friction.coulomb', {}),
    ('shoulder.effort_limit', True), ('elbow.origin_xyz', [[1.0], [2.0], [3.0]]),
    ('payload.com', None), ('payload.joint', 6), ('payload.inertia', []),
    ('velocity_source', 6), ('include_gravity', 'abc'), ('use_sim_time', 6),
    (f'{QOS}.depth', 'abc'),
]
# Each tool's arguments besides the robot file: its work starts only after the file is read.
TOOLS = {
    'compute_torques': (compute_torques.main, ['--position', '0.1,0.2']),
    'torque_profile': (torque_profile.main, ['motion.csv']),
    'identify_dynamics': (identify_dynamics.main, ['recording.csv']),
}


def _message(path) -> str:
    with pytest.raises(ConfigError) as raised:
        load_model(path)
    return str(raised.value)


@pytest.mark.parametrize('tool', TOOLS)
@pytest.mark.parametrize('key, value', CASES, ids=[f'{key}={value!r}' for key, value in CASES])
def test_each_tool_gives_load_model_s_one_line(tmp_path, capsys, tool, key, value):
    main, arguments = TOOLS[tool]
    path = robot_file(tmp_path / 'robot.yaml', key, value)
    message = _message(path)
    assert expected_message(message, str(path), key), message
    code = main(['--params-file', str(path), *arguments])
    captured = capsys.readouterr()
    assert code == 1
    assert captured.out == ''
    assert captured.err == f'{tool}: error: {message}\n'


@pytest.mark.parametrize('tool', TOOLS)
def test_the_installed_programs_exit_1_without_a_traceback(tmp_path, tool):
    path = robot_file(tmp_path / 'robot.yaml', 'joints', 6)
    result = subprocess.run([console_script(tool), '--params-file', str(path),
                             *TOOLS[tool][1]], capture_output=True, text=True, timeout=120)
    assert result.returncode == 1
    assert result.stderr == (f'{tool}: error: {path}: joints: must be a list of joint names, '
                             'got 6\n')
