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

"""MuJoCo is optional: without it the MJCF is still written, and the plant says what to install."""

import subprocess
import sys

import pytest
from support import CONFIG

# Run with mujoco unimportable, as in an environment without the physics extra.
BLOCKED = """
import importlib.abc, sys
class Blocked(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] == 'mujoco':
            raise ImportError(f'{name} is blocked: not installed here')
sys.meta_path.insert(0, Blocked())
"""


def _run(code, *arguments):
    return subprocess.run([sys.executable, '-c', BLOCKED + code, *arguments],
                          capture_output=True, text=True, timeout=120)


def test_without_mujoco_the_mjcf_is_written_and_the_arm_says_what_to_install():
    result = _run(f"""
from inverse_dynamics import ConfigError, load_model, SimulatedArm, simulation_model
model = load_model({str(CONFIG / 'seed_robot.yaml')!r})
print(simulation_model(model).xml.count('<joint '))
try:
    SimulatedArm(model)
except ConfigError as error:
    print(error)
""")
    assert result.returncode == 0, result.stderr
    joints, message = result.stdout.splitlines()
    assert joints == '6'
    assert message.startswith('the simulated arm needs MuJoCo: pip install mujoco (or run make')


@pytest.mark.dds
def test_simulate_arm_without_mujoco_exits_1_with_the_hint():
    result = _run('from inverse_dynamics.tools.cli import simulate_arm_main\n'
                  'sys.exit(simulate_arm_main(["simulate_arm"]))\n')
    assert result.returncode == 1, result.stdout + result.stderr
    assert 'simulate_arm: error: the simulated arm needs MuJoCo: pip install mujoco' \
        in result.stderr
    assert 'Traceback' not in result.stderr
