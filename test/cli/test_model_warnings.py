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
The triangle-inequality warning where a newcomer meets it: the tools and the node's notes.

The shipped robots declare their Izz-only inertias (``planar_inertias: true``): no warning on
a first run. A user's copy of the same file without the declaration is warned about, by every
tool and by the node (at start-up; a parameter change does not repeat it).
"""

import subprocess

from inverse_dynamics.node.configuration import change_notes, configure, startup_values
from inverse_dynamics.robot_files.params_file import parameters_for_node
import pytest
from support import CONFIG, console_script

SEED = CONFIG / 'seed_robot.yaml'
STATE = '--position=0.87,0.52,0.15,1.57,-0.52,0.17'
NODE = '/inverse_dynamics'


def _undeclared_copy(tmp_path):
    path = tmp_path / 'my_robot.yaml'
    path.write_text(SEED.read_text().replace('planar_inertias: true', ''))
    return path


def _warning(path):
    return (f'{path}: inertia of joint1, joint2, joint3, joint4, joint5, '
            'joint6: principal moments violate the triangle inequality, so no rigid body has '
            'them (exact only for rotation about one principal axis; a robot whose revolute '
            'axes are all parallel can declare planar_inertias: true)')


def _plan(tmp_path):
    plan = tmp_path / 'plan.csv'
    rows = ['time,' + ','.join(f'position.joint{index}' for index in range(1, 7))]
    rows += [f'{0.01 * step},' + ','.join([f'{0.01 * step}'] * 6) for step in range(20)]
    plan.write_text('\n'.join(rows) + '\n')
    return plan


TOOLS = {
    'compute_torques': lambda robot, tmp_path: ['--params-file', robot, STATE],
    'compute_torques --symbolic': lambda robot, tmp_path: ['--params-file', robot, '--symbolic'],
    'torque_profile': lambda robot, tmp_path: ['--params-file', robot, _plan(tmp_path)],
}


@pytest.mark.parametrize('tool', TOOLS)
def test_the_shipped_robot_gives_no_warning_and_an_undeclared_copy_does(tool, tmp_path):
    program = tool.split()[0]
    for robot, warned in ((SEED, False), (_undeclared_copy(tmp_path), True)):
        arguments = [str(argument) for argument in TOOLS[tool](robot, tmp_path)]
        result = subprocess.run([console_script(program), *arguments], capture_output=True,
                                text=True, timeout=300)
        assert result.returncode == 0, result.stderr
        warnings = [line for line in result.stderr.splitlines() if 'warning' in line.lower()]
        expected = [f'{program}: warning: {_warning(robot)}'] if warned else []
        assert warnings == expected, result.stderr


def _node_notes(path):
    """Return the node's (information, warnings) at start-up and after a payload change."""
    overrides = parameters_for_node(path, NODE)  # what rcl gives the node of --params-file
    startup = startup_values(overrides, [str(path)], NODE)
    values, names = dict(startup.values), startup.model_names
    logged = set()
    first = configure(values, names, startup.source)
    notes = [change_notes(None, first, logged)]
    values['joint6.mass'] = 1.3
    notes.append(change_notes(first, configure(values, names, startup.source), logged))
    return notes


def test_the_node_notes_a_declared_robot_and_warns_once_about_an_undeclared_one(tmp_path):
    (information, warnings), (again, warned_again) = _node_notes(SEED)
    assert warnings == [] and warned_again == [] and again == []
    assert information == [
        f'{SEED}: planar_inertias: every revolute axis is parallel to [0.0, 0.0, 1.0] (base '
        'axes), so only the inertia about it acts; the inertias of joint1, joint2, joint3, '
        'joint4, joint5, joint6 are not those of rigid bodies, as declared',
        f'model from {SEED}: 6 joints (joint1, joint2, joint3, joint4, joint5, joint6)']
    copy = _undeclared_copy(tmp_path)
    (information, warnings), (again, warned_again) = _node_notes(copy)
    assert warnings == [_warning(copy)]
    assert information == [f'model from {copy}: 6 joints (joint1, joint2, joint3, joint4, '
                           'joint5, joint6)']
    assert warned_again == [] and again == []  # once per node, not per parameter change
