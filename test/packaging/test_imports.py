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

"""The core never imports ROS: every module but the node and the harness imports without it."""

from pathlib import Path
import subprocess
import sys

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / 'inverse_dynamics'
ROS_MODULES = ('rclpy', 'rcl_interfaces', 'sensor_msgs', 'std_msgs', 'diagnostic_msgs',
               'geometry_msgs', 'trajectory_msgs', 'builtin_interfaces', 'ament_index_python')
ROS_MODULES_OF_THE_PACKAGE = ('inverse_dynamics.node', 'inverse_dynamics.testing')
# Run with every ROS package unimportable, as in a plain virtual environment without them.
BLOCKED = f"""
import importlib.abc, sys
class Blocked(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in {ROS_MODULES!r}:
            raise ImportError(f'{{name}} is blocked: ROS is not installed here')
sys.meta_path.insert(0, Blocked())
"""


def core_modules():
    names = sorted(f'inverse_dynamics.{path.stem}' for path in PACKAGE.glob('*.py')
                   if path.stem != '__init__')
    return ['inverse_dynamics'] + [name for name in names
                                   if name not in ROS_MODULES_OF_THE_PACKAGE]


def _run(code):
    return subprocess.run([sys.executable, '-c', BLOCKED + code], capture_output=True,
                          text=True, timeout=120)


@pytest.mark.parametrize('module', core_modules())
def test_module_imports_without_ros(module):
    result = _run(f'import {module}\n'
                  'leaked = sorted(m for m in sys.modules if m.split(".")[0] in '
                  f'{ROS_MODULES!r})\n'
                  'print(leaked)\n')
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == '[]'


@pytest.mark.parametrize('module', ROS_MODULES_OF_THE_PACKAGE)
def test_the_blocker_works_on_the_modules_that_need_ros(module):
    result = _run(f'import {module}\n')
    assert result.returncode != 0
    assert 'is blocked: ROS is not installed here' in result.stderr
