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

"""The README's promises: its commands run as written and its reference is complete."""

import importlib.metadata
import os
from pathlib import Path
import re
import shlex
import subprocess

from inverse_dynamics.model import INERTIA_KEYS, JOINT_KEYS, TOP_LEVEL_KEYS
from inverse_dynamics.options import NODE_OPTIONS
import pytest
from support import console_script

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / 'README.md').read_text()
BLOCKS = re.findall(r'```[a-z]*\n(.*?)```', README, flags=re.S)


def _command_blocks(program):
    """Return (command words, next block) for each block that runs ``program``."""
    found = []
    for index, block in enumerate(BLOCKS):
        text = block.replace('\\\n', ' ')
        if text.startswith(program + ' '):
            words = shlex.split(text.splitlines()[0])
            following = BLOCKS[index + 1] if index + 1 < len(BLOCKS) else ''
            found.append((words, following))
    return found


def _run(words):
    return subprocess.run([console_script(words[0]), *words[1:]], cwd=ROOT, capture_output=True,
                          text=True, timeout=120, env=dict(os.environ))


def test_compute_torques_example_prints_what_the_readme_shows():
    examples = _command_blocks('compute_torques')
    assert examples, 'the README shows no compute_torques command'
    for words, shown in examples:
        result = _run(words)
        assert result.returncode == 0, result.stderr
        assert result.stdout == shown


@pytest.mark.parametrize('option', NODE_OPTIONS, ids=lambda option: option.name)
def test_every_node_parameter_is_documented_with_its_type_and_default(option):
    row = re.search(rf'^\| `{option.name}` \| (\w+) \| `([^`]*)` \|', README, flags=re.M)
    assert row, f'{option.name} has no row in the parameter table'
    kind, default = row.groups()
    expected_kind = {bool: 'bool', float: 'double', str: 'string'}[type(option.default)]
    assert kind == expected_kind
    if isinstance(option.default, bool):
        assert default == str(option.default).lower()
    elif isinstance(option.default, float):
        assert float(default) == option.default
    else:
        assert default.strip("'") == option.default


@pytest.mark.parametrize('key', [f'<joint>.{key.name}' for key in JOINT_KEYS
                                 if not key.name.startswith('inertia.')]
                         + [key.name for key in TOP_LEVEL_KEYS])
def test_every_model_key_has_a_row_in_the_file_format_table(key):
    assert re.search(rf'^\| `{re.escape(key)}` \|', README, flags=re.M), key


def test_inertia_keys_have_a_row_in_the_file_format_table():
    assert '\n| `<joint>.inertia.{' + ','.join(INERTIA_KEYS) + '}` |' in README


def test_urdf_to_params_example_prints_what_the_readme_shows():
    # example-robot-data (test-only) ships the URDF
    urdf = importlib.metadata.distribution('example-robot-data').locate_file(
        'cmeel.prefix/share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf')
    examples = _command_blocks('urdf_to_params')
    assert examples, 'the README shows no urdf_to_params command'
    for words, shown in examples:
        assert words == ['urdf_to_params', 'ur5_robot.urdf']
        result = _run(['urdf_to_params', str(urdf)])
        assert result.returncode == 0, result.stderr
        lines = iter(result.stdout.splitlines())
        for expected in shown.splitlines():
            if expected.strip() in ('# ...', '...'):
                continue
            assert expected in lines, f'{expected!r} is not in the output (in order)'
