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
The README's and every doc/ page's promises: they run as written and print what they show.

Tables list every key, and links lead somewhere. The code blocks of each page say what they
are, and run in the page's order: ``sh`` blocks are commands that run here (a virtual
environment, no ROS install); they run literally, in one shell per page whose ``source`` and
``export`` lines carry over from block to block, and a ``text`` block right after one is its
expected output. ``bash`` blocks need a ROS 2 installation and are not run: every line of them
must start with one of the programs of such an installation, so that a command that could run
here cannot hide there. ``python`` blocks run (and a ``text`` block right after one is what
they print), run under pytest when they define a test, or, when their opening comment says that
they need a ROS 2 installation (the launch file, a script that talks to a controller), are
compiled. Commands that cannot run inside this test are listed in NOT_RUN_HERE with the reason
and a check that they exist; pages whose walk-throughs their tools' tests run (in a copy of the
tree, to compare the files they write) are listed in RUN_BY.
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

README = 'README.md'
PAGES = [README] + sorted(f'doc/{path.name}' for path in (ROOT / 'doc').glob('*.md'))
TEXT = {page: (ROOT / page).read_text() for page in PAGES}
FRONT_DOOR_LINES = 300
# The page that holds each table.
PARAMETERS_PAGE = 'doc/topics_and_parameters.md'
ROBOT_FILE_PAGE = 'doc/robot_file.md'
# Pages whose walk-throughs run in their tools' tests (file, test function).
RUN_BY = {
    'doc/identification.md': ('test/cli/test_identify_dynamics.py',
                              'test_the_walk_through_in_the_doc_runs_as_written'),
    'doc/motor_sizing.md': ('test/cli/test_torque_profile.py',
                            'test_the_motor_sizing_walk_through_runs_as_written'),
}
# Commands that cannot run inside this test: why, and a command that must succeed instead.
NOT_RUN_HERE = {
    'make test': ('it is the command that runs this test', 'make -n test'),
    'make lint': ('the linters run as tests of their own (test/lint)', 'make -n lint'),
    '.venv/bin/python -m pytest test/core -q': (
        'make test runs that layer itself', '.venv/bin/python -m pytest test/core -q --co'),
    '.venv/bin/pip install pytest==9.2.0': (
        'the test tools are installed here; it must be their pin',
        "grep -qx 'pytest==9.2.0' requirements-test.txt"),
}
# Programs of a ROS 2 installation, or steps of setting up a workspace for one.
ROS_INSTALL_COMMANDS = ('ros2 ', 'colcon ', 'rosdep ', 'source install/setup.bash', 'mkdir ',
                        'cd ')
NEEDS_ROS = 'needs a ROS 2 installation'
ENVIRONMENT = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                   ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID') or str(11 + os.getpid() % 9))
TIMEOUT = 300


def _blocks(page):
    """Return the page's code blocks: (language, text, whether it follows the previous one)."""
    fenced = list(re.finditer(r'^ *```([a-z]*)\n(.*?)^ *```\n', TEXT[page], flags=re.S | re.M))
    return [(match.group(1), _dedent(match.group(2)),
             index > 0 and match.start() == fenced[index - 1].end())
            for index, match in enumerate(fenced)]


def _dedent(text):
    """Return a block's text without the indentation of a list item around it."""
    lines = text.splitlines(keepends=True)
    indent = min((len(line) - len(line.lstrip(' ')) for line in lines if line.strip()),
                 default=0)
    return ''.join(line[indent:] for line in lines)


def _all_blocks(language):
    return [(page, text) for page in PAGES for kind, text, _ in _blocks(page) if kind == language]


def _commands(text):
    """Return the command lines of a shell block (continuations joined, comments dropped)."""
    lines = []
    for line in text.replace('\\\n', ' ').splitlines():
        line = line.strip()
        if line and not line.startswith('#'):
            lines.append(line)
    return lines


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


class Shell:
    """One terminal per page: source and export lines carry over, as they would."""

    def __init__(self):
        """Start with nothing sourced or exported."""
        self.state = ''
        self.ran = []  # the programs run, in order
        self.printed = []  # the stdout of every command

    def run(self, text):
        """Run a sh block; return the stdout of its last command that ran (None: none ran)."""
        output = None
        for command in _commands(text):
            words = shlex.split(command, comments=True)
            plain = ' '.join(words)
            if plain in NOT_RUN_HERE:
                reason, check = NOT_RUN_HERE[plain]
                assert _bash(check).returncode == 0, f'{plain} ({reason}): {check} failed'
                continue
            if words[0] in ('source', 'export'):
                self.state += command + '\n'
                continue
            if words[0] == 'inverse_dynamics_node':
                code, log = _run_node(self.state, command)
                assert code == 0 and 'subscribed to' in log, log
            else:
                result = _bash(self.state + command, timeout=TIMEOUT)
                assert result.returncode == 0, f'{command}:\n{result.stdout}{result.stderr}'
                output = result.stdout
                self.printed.append(output)
            self.ran.append(words[0])
        return output


def _needs_ros(text):
    """Return whether the comment lines that open a python block say it needs ROS."""
    opening = []
    for line in text.splitlines():
        if not line.startswith('#'):
            break
        opening.append(line)
    return NEEDS_ROS in ' '.join(opening)


def _run_python(text, tmp_path):
    """Run a python block as its kind says; return what it printed (None: nothing to show)."""
    if _needs_ros(text):
        compile(text, 'example.py', 'exec')
        return None
    if re.search(r'^def test_', text, flags=re.M):
        path = tmp_path / f'test_example_{len(list(tmp_path.iterdir()))}.py'
        path.write_text(text)
        result = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider',
                                 str(path)], cwd=ROOT, capture_output=True, text=True,
                                env=ENVIRONMENT, timeout=TIMEOUT)
        assert result.returncode == 0, result.stdout + result.stderr
        tests = len(re.findall(r'^def test_', text, flags=re.M))
        assert f'{tests} passed' in result.stdout, result.stdout
        return None
    result = subprocess.run([sys.executable, '-c', text], cwd=ROOT, capture_output=True,
                            text=True, env=ENVIRONMENT, timeout=TIMEOUT)
    assert result.returncode == 0, result.stderr
    return result.stdout


def _check_ros_commands(text):
    for command in _commands(text):
        first = command.split('&&')[0].strip()
        assert first.startswith(ROS_INSTALL_COMMANDS), command


@pytest.mark.parametrize('page', [page for page in PAGES if page not in RUN_BY])
def test_every_block_of_the_page_runs_as_written(page, tmp_path):
    shell = Shell()
    shown = None  # what the previous block printed
    for language, text, follows in _blocks(page):
        if language == 'text' and follows and shown is not None:
            assert shown == text, f'{page}: printed\n{shown}\nshown\n{text}'
        shown = None
        if language == 'sh':
            shown = shell.run(text)
        elif language == 'python':
            shown = _run_python(text, tmp_path)
        elif language == 'bash':
            _check_ros_commands(text)
    if page == README:
        # The front door's runnable commands, as a new user meets them.
        assert {'make', 'compute_torques', 'inverse_dynamics_node',
                'urdf_to_params'} <= set(shell.ran)
        # make demo's summary, quoted in the prose, is what it printed.
        (summary,) = [text for language, text, _ in _blocks(README)
                      if text.startswith('Summary: ')]
        assert any(summary in output for output in shell.printed), summary


@pytest.mark.parametrize('page', RUN_BY)
def test_the_walk_throughs_run_by_their_tools_tests_exist(page):
    path, name = RUN_BY[page]
    source = (ROOT / path).read_text()
    assert f'def {name}(' in source and page.split('/')[-1] in source, (path, name)
    assert any(language == 'sh' for language, _, _ in _blocks(page))


def test_the_front_door_is_short_and_leads_to_every_page():
    assert len(TEXT[README].splitlines()) <= FRONT_DOOR_LINES
    linked = {target for target, _ in _links(README)}
    assert set(PAGES) - {README} <= linked, set(PAGES) - {README} - linked


def _links(page):
    """Yield (file, anchor) of every relative link of a page, the file relative to the root."""
    for target in re.findall(r'\]\(([^)\s]+)\)', TEXT[page]):
        if re.match(r'[a-z]+:', target):
            continue
        path, _, anchor = target.partition('#')
        resolved = (ROOT / page).parent / path if path else ROOT / page
        yield os.path.relpath(resolved.resolve(), ROOT), anchor


def _anchors(page):
    """Return the anchors GitHub gives the headings of a page."""
    headings = re.findall(r'^#+ (.*)$', TEXT[page], flags=re.M)
    return {re.sub(r'[^\w\- ]', '', heading.lower()).replace(' ', '-') for heading in headings}


@pytest.mark.parametrize('page', PAGES)
def test_every_link_leads_to_a_file_and_heading(page):
    for target, anchor in _links(page):
        assert (ROOT / target).exists(), f'{page}: {target}'
        if anchor:
            assert target.endswith('.md') and anchor in _anchors(target), \
                f'{page}: {target}#{anchor}'


def test_bash_blocks_exist_and_hold_only_commands_of_a_ros_installation():
    blocks = _all_blocks('bash')
    assert len(blocks) >= 5
    for _, text in blocks:
        _check_ros_commands(text)


def test_the_manual_steps_keep_dds_on_the_machine_on_a_domain_of_their_own():
    (first, *_) = [text for language, text, _ in _blocks(README) if language == 'sh'
                   and 'source .venv/bin/activate' in text]
    exports = {command.split('=')[0] for command in _commands(first)
               if command.startswith('export ')}
    assert {'export ROS_AUTOMATIC_DISCOVERY_RANGE', 'export ROS_DOMAIN_ID'} <= exports


def test_the_python_api_example_prints_the_seed_torques():
    (example,) = [text for _, text in _all_blocks('python') if 'mass_and_coriolis(' in text]
    assert _run_python(example, None).strip() == '7.7023, 3.7665, 0.4200, 0.0091, 0.0086, 0.0010'


def test_the_harness_example_is_a_ten_line_test():
    (example,) = [text for _, text in _all_blocks('python')
                  if 'def test_gravity_compensation_of_my_arm' in text]
    body = example[example.index('def test_'):].strip().splitlines()
    assert len(body) <= 10


def test_the_launch_file_is_in_the_launch_page():
    (launch,) = [text for page, text in _all_blocks('python')
                 if 'generate_launch_description' in text]
    assert _needs_ros(launch)
    compile(launch, 'bringup.launch.py', 'exec')


def test_the_annotated_seed_robot_is_the_shipped_file():
    (block,) = [text for _, text in _all_blocks('yaml') if 'joint1' in text]
    shown = _parameters_shown(block)
    shipped = load_parameters_file(ROOT / 'config' / 'seed_robot.yaml')
    assert shown and all(shipped[name] == value for name, value in shown.items()), shown
    assert shown['planar_inertias'] is True


def _parameters_shown(text):
    from inverse_dynamics.mathematics.model import flatten_parameters

    return flatten_parameters(yaml.safe_load(text)['/**']['ros__parameters'])


@pytest.mark.parametrize('option', NODE_OPTIONS, ids=lambda option: option.name)
def test_every_node_parameter_is_documented_with_its_type_and_default(option):
    row = re.search(rf'^\| `{option.name}` \| (\w+) \| `([^`]*)` \|', TEXT[PARAMETERS_PAGE],
                    flags=re.M)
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
    assert re.search(rf'^\| `{re.escape(key)}` \|', TEXT[ROBOT_FILE_PAGE], flags=re.M), key


def test_inertia_keys_have_a_row_in_the_file_format_table():
    table = TEXT[ROBOT_FILE_PAGE]
    assert '\n| `<joint>.inertia.{' + ','.join(INERTIA_KEYS) + '}` |' in table
    assert '\n| `payload.inertia.{' + ','.join(INERTIA_KEYS) + '}` |' in table


def test_every_drop_reason_is_documented():
    from inverse_dynamics.node.joint_step import DROP_REASONS

    for reason in DROP_REASONS:
        assert re.search(rf'^\| `{reason}` \|', TEXT[PARAMETERS_PAGE], flags=re.M), reason


def test_urdf_to_params_ur5_output_is_what_the_robot_file_page_shows():
    # example-robot-data (test-only) ships the URDF
    urdf = Path(importlib.metadata.distribution('example-robot-data').locate_file(
        'cmeel.prefix/share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf'))
    (shown,) = [text for _, text in _all_blocks('text')
                if text.startswith('$ urdf_to_params ur5_robot.urdf')]
    result = subprocess.run([sys.executable, '-m', 'inverse_dynamics.tools.urdf_to_params',
                             str(urdf)], capture_output=True, text=True, timeout=TIMEOUT)
    assert result.returncode == 0, result.stderr
    lines = iter(result.stdout.splitlines())
    for expected in shown.splitlines()[1:]:
        if expected.strip() in ('# ...', '...'):
            continue
        assert expected in lines, f'{expected!r} is not in the output (in order)'
