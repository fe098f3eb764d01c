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
import re
import subprocess
import sys

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / 'inverse_dynamics'
ROS_MODULES = ('rclpy', 'rcl_interfaces', 'sensor_msgs', 'std_msgs', 'diagnostic_msgs',
               'geometry_msgs', 'trajectory_msgs', 'builtin_interfaces', 'ament_index_python')
# The subpackages, each listed: a new one must be added here (a test checks the list).
SUBPACKAGES = ('mathematics', 'robot_files', 'node', 'offline', 'tools', 'plant')
# The only modules that import rclpy and message packages: the node's and the harness.
ROS_MODULES_OF_THE_PACKAGE = ('inverse_dynamics.node.inverse_dynamics_node',
                              'inverse_dynamics.node.simulate_arm_node',
                              'inverse_dynamics.testing')
# Run with every ROS package unimportable, as in a plain virtual environment without them.
BLOCKED = f"""
import importlib.abc, sys
class Blocked(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in {ROS_MODULES!r}:
            raise ImportError(f'{{name}} is blocked: ROS is not installed here')
sys.meta_path.insert(0, Blocked())
"""


def all_modules():
    names = []
    for path in sorted(PACKAGE.rglob('*.py')):
        parts = path.relative_to(PACKAGE.parent).with_suffix('').parts
        if parts[-1] == '__init__':
            parts = parts[:-1]
        names.append('.'.join(parts))
    return names


def core_modules():
    return [name for name in all_modules() if name not in ROS_MODULES_OF_THE_PACKAGE]


def test_every_subpackage_is_listed():
    found = sorted(path.parent.name for path in PACKAGE.glob('*/__init__.py'))
    assert found == sorted(SUBPACKAGES)
    for subpackage in SUBPACKAGES:
        assert f'inverse_dynamics.{subpackage}' in core_modules()


def test_the_top_level_holds_the_api_the_harness_and_the_subpackages_only():
    entries = sorted(path.name for path in PACKAGE.iterdir() if path.name != '__pycache__')
    assert entries == sorted(['__init__.py', 'testing.py', *SUBPACKAGES])


def test_no_module_is_over_900_lines():
    lengths = {str(path.relative_to(PACKAGE)): len(path.read_text().splitlines())
               for path in PACKAGE.rglob('*.py')}
    assert {name: lines for name, lines in lengths.items() if lines > 900} == {}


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


HARNESS_NAMES = ('Probe', 'RosContext', 'running_node', 'start_node', 'unique_namespace',
                 'wait_for', 'closed_loop', 'EffortController', 'JointStateRecorder',
                 'RosProcess')


def test_every_public_name_resolves_and_only_the_harness_needs_ros():
    import inverse_dynamics
    assert len(set(inverse_dynamics.__all__)) == len(inverse_dynamics.__all__)
    core_names = [name for name in inverse_dynamics.__all__ if name not in HARNESS_NAMES]
    result = _run('import inverse_dynamics\n'
                  f'values = [getattr(inverse_dynamics, name) for name in {core_names!r}]\n'
                  'print(len(values), sorted(m for m in sys.modules if m.split(".")[0] in '
                  f'{ROS_MODULES!r}))\n')
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == [str(len(core_names)), '[]']
    for name in HARNESS_NAMES:
        assert getattr(inverse_dynamics, name) is getattr(
            __import__('inverse_dynamics.testing', fromlist=[name]), name)
    with pytest.raises(AttributeError, match='no attribute'):
        inverse_dynamics.not_a_name


def _python_blocks(path):
    return re.findall(r'```python\n(.*?)```', path.read_text(), re.S)


def test_the_documents_use_the_public_api_only():
    import inverse_dynamics
    documents = [PACKAGE.parent / 'README.md', *sorted((PACKAGE.parent / 'doc').glob('*.md'))]
    used = set()
    for path in documents:
        for block in _python_blocks(path):
            assert not re.search(r'\binverse_dynamics\.\w+\.', block), path
            for names in re.findall(r'from inverse_dynamics import \(?([^)\n]*(?:\n[^)\n]*)*?)'
                                    r'(?:\)|\n)', block):
                used.update(name.strip() for name in names.replace('\n', ',').split(',')
                            if name.strip())
    assert used and used <= set(inverse_dynamics.__all__), used - set(inverse_dynamics.__all__)


def test_layout_picture_is_drawn_from_the_tree(tmp_path):
    # doc/layout.svg shows the subpackages, their modules and their imports, read from the
    # source: after adding or moving a module, run python scripts/draw_layout.py.
    output = tmp_path / 'layout.svg'
    result = subprocess.run([sys.executable, str(PACKAGE.parent / 'scripts' / 'draw_layout.py'),
                             str(output)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout == f'wrote {output}\n'
    drawn = output.read_text()
    assert drawn == (PACKAGE.parent / 'doc' / 'layout.svg').read_text(), \
        'doc/layout.svg is out of date: run python scripts/draw_layout.py'
    for subpackage in SUBPACKAGES:
        assert f'>{subpackage}/<' in drawn
