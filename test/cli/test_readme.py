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
The README's promises: its commands run as written, its examples print what it shows.

The README's code blocks say what they are: ``sh`` blocks are commands that run here (a
virtual environment, no ROS install); they run literally, in order, in one shell whose
``source`` and ``export`` lines carry over from block to block, and a ``text`` block right after
one is its expected output. ``bash`` blocks need a ROS 2 installation and are not run: every
line of them must start with one of the programs of such an installation, so that a command
that could run here cannot hide there. ``python`` blocks run (the API example), run under
pytest (the test-harness example), or, for the launch file, are compiled.
"""

import importlib.metadata
import os
from pathlib import Path
import re
import shlex
import signal
import subprocess
import sys
import time

from inverse_dynamics import load_parameters_file
from inverse_dynamics.mathematics.model import (
    INERTIA_KEYS, JOINT_KEYS, PAYLOAD_KEYS, TOP_LEVEL_KEYS)
from inverse_dynamics.node.options import NODE_OPTIONS
import pytest
from support import ROOT
import yaml

README = (ROOT / 'README.md').read_text()
_FENCED = list(re.finditer(r'^```([a-z]*)\n(.*?)^```\n', README, flags=re.S | re.M))
BLOCKS = [(match.group(1), match.group(2)) for match in _FENCED]
# A text block is a command's output when nothing but the fence separates it from the block.
_ADJACENT = {index for index in range(1, len(_FENCED))
             if _FENCED[index].start() == _FENCED[index - 1].end()}
# Commands that cannot run inside this test, and why; make -n checks that they exist.
NOT_RUN_HERE = {
    'make test': 'it is the command that runs this test',
    'make lint': 'the linters run as tests of their own (test/lint)',
}
# Programs of a ROS 2 installation, or steps of setting up a workspace for one.
ROS_INSTALL_COMMANDS = ('ros2 ', 'colcon ', 'rosdep ', 'source install/setup.bash', 'mkdir ',
                        'cd ')
ENVIRONMENT = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                   ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID') or str(11 + os.getpid() % 9))
TIMEOUT = 300


def _commands(text):
    """Return the command lines of a shell block (continuations joined, comments dropped)."""
    lines = []
    for line in text.replace('\\\n', ' ').splitlines():
        line = line.strip()
        if line and not line.startswith('#'):
            lines.append(line)
    return lines


def _shell_blocks():
    """Yield (commands, expected output or None) for each sh block, in order."""
    for index, (language, text) in enumerate(BLOCKS):
        if language != 'sh':
            continue
        following = BLOCKS[index + 1] if index + 1 in _ADJACENT else ('', '')
        yield _commands(text), following[1] if following[0] == 'text' else None


def _bash(script, **kwargs):
    return subprocess.run(['bash', '-e', '-c', script], cwd=ROOT, env=ENVIRONMENT,
                          capture_output=True, text=True, **kwargs)


def _run_node(state, command):
    """Start a long-running node command, wait until it serves, stop it with Ctrl-C."""
    process = subprocess.Popen(['bash', '-e', '-c', state + f'exec {command}'], cwd=ROOT,
                               env=ENVIRONMENT, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
    output = []
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            line = process.stdout.readline()
            if not line:
                break
            output.append(line)
            if 'subscribed to' in line:
                break
        process.send_signal(signal.SIGINT)
        output.append(process.communicate(timeout=30)[0])
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    return process.returncode, ''.join(output)


def test_every_sh_command_runs_as_written():
    state = ''  # source and export lines carry over, as in one terminal
    ran, printed = [], []
    for commands, shown in _shell_blocks():
        outputs = []
        for command in commands:
            words = shlex.split(command, comments=True)
            plain = ' '.join(words)
            if plain in NOT_RUN_HERE:
                assert _bash(f'make -n {words[1]}').returncode == 0, plain
                continue
            if words[0] in ('source', 'export'):
                state += command + '\n'
                continue
            if words[0] == 'inverse_dynamics_node':
                code, output = _run_node(state, command)
                assert code == 0 and 'subscribed to' in output, output
            else:
                result = _bash(state + command, timeout=TIMEOUT)
                assert result.returncode == 0, f'{command}:\n{result.stdout}{result.stderr}'
                outputs.append(result.stdout)
                printed.append(result.stdout)
            ran.append(words[0])
        if shown is not None and outputs:
            assert outputs[-1] == shown
    # The README's runnable commands, as a new user meets them.
    assert {'make', 'compute_torques', 'inverse_dynamics_node', 'urdf_to_params'} <= set(ran)
    # make demo's summary, quoted in the prose, is what it printed.
    (summary,) = [text for language, text in BLOCKS if text.startswith('Summary: ')]
    assert any(summary in output for output in printed), summary


def test_bash_blocks_hold_only_commands_of_a_ros_installation():
    blocks = [text for language, text in BLOCKS if language == 'bash']
    assert blocks
    for text in blocks:
        for command in _commands(text):
            first = command.split('&&')[0].strip()
            assert first.startswith(ROS_INSTALL_COMMANDS), command


def _python_blocks(marker):
    return [text for language, text in BLOCKS if language == 'python' and marker in text]


def test_the_python_api_example_runs():
    (example,) = _python_blocks('inverse_dynamics_batch(')
    result = subprocess.run([sys.executable, '-c', example], cwd=ROOT, capture_output=True,
                            text=True, timeout=TIMEOUT)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == '7.7023, 3.7665, 0.4200, 0.0091, 0.0086, 0.0010'


def test_the_testing_example_passes_under_pytest(tmp_path):
    (example,) = _python_blocks('running_node')
    path = tmp_path / 'test_readme_example.py'
    path.write_text(example)
    result = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider',
                             str(path)], cwd=ROOT, capture_output=True, text=True,
                            env=ENVIRONMENT, timeout=TIMEOUT)
    assert result.returncode == 0, result.stdout + result.stderr
    assert '1 passed' in result.stdout
    body = example[example.index('def test_'):].strip().splitlines()
    assert len(body) <= 10  # a ten-line test


def test_the_launch_file_is_valid_python():
    (launch,) = _python_blocks('generate_launch_description')
    compile(launch, 'bringup.launch.py', 'exec')


def test_the_annotated_seed_robot_is_the_shipped_file():
    (block,) = [text for language, text in BLOCKS if language == 'yaml' and 'joint1' in text]
    shown = _parameters_shown(block)
    shipped = load_parameters_file(ROOT / 'config' / 'seed_robot.yaml')
    assert shown and all(shipped[name] == value for name, value in shown.items()), shown


def _parameters_shown(text):
    from inverse_dynamics.mathematics.model import flatten_parameters

    return flatten_parameters(yaml.safe_load(text)['/**']['ros__parameters'])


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
                         + [key.name for key in TOP_LEVEL_KEYS + PAYLOAD_KEYS
                            if not key.name.startswith('payload.inertia.')])
def test_every_model_key_has_a_row_in_the_file_format_table(key):
    assert re.search(rf'^\| `{re.escape(key)}` \|', README, flags=re.M), key


def test_inertia_keys_have_a_row_in_the_file_format_table():
    assert '\n| `<joint>.inertia.{' + ','.join(INERTIA_KEYS) + '}` |' in README
    assert '\n| `payload.inertia.{' + ','.join(INERTIA_KEYS) + '}` |' in README


def test_every_drop_reason_is_documented():
    from inverse_dynamics.node.joint_step import DROP_REASONS

    for reason in DROP_REASONS:
        assert re.search(rf'^\| `{reason}` \|', README, flags=re.M), reason


def test_urdf_to_params_ur5_output_is_what_the_readme_shows():
    # example-robot-data (test-only) ships the URDF
    urdf = Path(importlib.metadata.distribution('example-robot-data').locate_file(
        'cmeel.prefix/share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf'))
    (shown,) = [text for language, text in BLOCKS
                if language == 'text' and text.startswith('$ urdf_to_params ur5_robot.urdf')]
    result = subprocess.run([sys.executable, '-m', 'inverse_dynamics.tools.urdf_to_params',
                             str(urdf)], capture_output=True, text=True, timeout=TIMEOUT)
    assert result.returncode == 0, result.stderr
    lines = iter(result.stdout.splitlines())
    for expected in shown.splitlines()[1:]:
        if expected.strip() in ('# ...', '...'):
            continue
        assert expected in lines, f'{expected!r} is not in the output (in order)'
