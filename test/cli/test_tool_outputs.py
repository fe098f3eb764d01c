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
Every output of every tool is checked before the work, and the outputs appear all or none.

Each output option of urdf_to_params, torque_profile and identify_dynamics meets a missing
directory, a directory in its place, a file where its directory should be and an unwritable
directory: the tool exits 1 with one line in one wording, writes nothing, and has not begun
its long work (which is replaced by a function that fails the test if called). A late failure
(a file size limit that the last output exceeds) leaves none of the outputs.
"""

import os
import subprocess
import sys

from inverse_dynamics.offline.csv_files import write_csv
from inverse_dynamics.tools import identify_dynamics, torque_profile, urdf_to_params
import numpy as np
from outputs_support import listing, unprivileged
import pytest
from support import CONFIG

PLANAR = str(CONFIG / 'planar_2r.yaml')
TOOLS = {'urdf_to_params': urdf_to_params, 'torque_profile': torque_profile,
         'identify_dynamics': identify_dynamics}
# The long work of each run, which must not start before the outputs are checked.
LONG_WORK = {'urdf_to_params': ('convert_urdf',),
             'torque_profile': ('read_recording', 'compute_efforts'),
             'identify_dynamics': ('read_recording', 'identify', 'excitation_trajectory')}
# (tool, option, output name, whether it is a directory, the other arguments)
OUTPUTS = [
    ('urdf_to_params', '--output', 'robot.yaml', False, [str(CONFIG / 'planar_2r.urdf')]),
    ('torque_profile', '--output', 'efforts.csv', False, ['--params-file', PLANAR, 'motion.csv']),
    ('torque_profile', '--output-bag', 'efforts_bag', True,
     ['--params-file', PLANAR, 'motion.csv']),
    ('torque_profile', '--plot', 'efforts.png', False, ['--params-file', PLANAR, 'motion.csv']),
    ('identify_dynamics', '--output', 'identified.yaml', False,
     ['--params-file', PLANAR, 'motion.csv']),
    ('identify_dynamics', '--plot', 'fit.png', False, ['--params-file', PLANAR, 'motion.csv']),
    ('identify_dynamics', '--excite', 'excitation.csv', False,
     ['--params-file', PLANAR, '--duration', '5']),
]
PROBLEMS = {
    'missing directory': (lambda tmp, name: None, 'missing/{name}',
                          'the directory {tmp}/missing does not exist'),
    'file for a directory': (lambda tmp, name: (tmp / 'file.txt').write_text('x'),
                             'file.txt/{name}', '{tmp}/file.txt is not a directory'),
    'directory in its place': (lambda tmp, name: (tmp / name).mkdir(), '{name}', None),
}


def _ids(cases):
    return [f'{tool} {option}' for tool, option, *_ in cases]


def _reason(problem, directory, tmp_path):
    reason = PROBLEMS[problem][2]
    if reason is None:
        reason = ('it exists already; choose a new name (a directory is never replaced)'
                  if directory else 'it is a directory')
    return reason.format(tmp=tmp_path)


def _motion(tmp_path):
    time = np.arange(40) * 0.01
    write_csv(tmp_path / 'motion.csv', time, {'position.shoulder': np.sin(time),
                                              'position.elbow': np.cos(3 * time)})


def _arguments(tmp_path, option, target, others):
    return [str(tmp_path / other) if other == 'motion.csv' else other
            for other in others] + [option, str(target)]


def _no_long_work(monkeypatch, tool):
    def refuse(*args, **kwargs):
        raise AssertionError('the long work began before the outputs were checked')

    for name in LONG_WORK[tool]:
        if hasattr(TOOLS[tool], name):
            monkeypatch.setattr(TOOLS[tool], name, refuse)


@pytest.mark.parametrize('problem', PROBLEMS)
@pytest.mark.parametrize('tool, option, name, directory, others', OUTPUTS, ids=_ids(OUTPUTS))
def test_a_bad_output_is_refused_before_the_work(tmp_path, capsys, monkeypatch, problem, tool,
                                                 option, name, directory, others):
    _motion(tmp_path)
    PROBLEMS[problem][0](tmp_path, name)
    before = listing(tmp_path)
    target = tmp_path / PROBLEMS[problem][1].format(name=name)
    _no_long_work(monkeypatch, tool)
    code = TOOLS[tool].main(_arguments(tmp_path, option, target, others))
    captured = capsys.readouterr()
    assert code == 1, captured.err
    assert captured.out == ''
    assert captured.err == (f'{tool}: error: {option}: {target}: cannot write: '
                            f'{_reason(problem, directory, tmp_path)}\n')
    assert listing(tmp_path) == before


UNWRITABLE = """
import sys
from inverse_dynamics.tools import {tool} as tool
def refuse(*args, **kwargs):
    raise AssertionError('the long work began before the outputs were checked')
for name in {names!r}:
    if hasattr(tool, name):
        setattr(tool, name, refuse)
sys.exit(tool.main(sys.argv[1:]))
"""


@pytest.mark.parametrize('tool, option, name, directory, others', OUTPUTS, ids=_ids(OUTPUTS))
def test_an_unwritable_directory_is_refused_before_the_work(tmp_path, tool, option, name,
                                                            directory, others):
    _motion(tmp_path)
    locked = tmp_path / 'locked'
    locked.mkdir()
    target = locked / name
    code = UNWRITABLE.format(tool=tool, names=LONG_WORK[tool])
    locked.chmod(0o555)
    try:
        result = subprocess.run(unprivileged([sys.executable, '-c', code, *_arguments(
            tmp_path, option, target, others)]), capture_output=True, text=True, timeout=120)
    finally:
        locked.chmod(0o755)
    assert result.returncode == 1, result.stderr
    assert result.stdout == ''
    assert result.stderr == (f'{tool}: error: {option}: {target}: cannot write: Permission '
                             'denied\n')
    assert listing(locked) == []


def test_two_options_cannot_name_one_file(tmp_path, capsys, monkeypatch):
    _no_long_work(monkeypatch, 'torque_profile')
    _motion(tmp_path)
    target = tmp_path / 'out.png'
    code = torque_profile.main(['--params-file', PLANAR, str(tmp_path / 'motion.csv'),
                                '--output', str(target), '--plot', str(target)])
    assert code == 1
    assert capsys.readouterr().err == (f'torque_profile: error: --plot: {target}: cannot '
                                       'write: it is also the output of --output\n')


LIMITED = """
import resource, signal, sys
import matplotlib.font_manager  # its cache is written before the limit
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, (12000, 12000))
from inverse_dynamics.tools.torque_profile import main
sys.exit(main(sys.argv[1:]))
"""


def test_a_late_failure_leaves_none_of_the_outputs(tmp_path):
    # The CSV (7 kB) and the bag (9 kB) fit below the limit, the plot (15 kB) does not: it is
    # written last, after the others are complete in their scratch directories.
    _motion(tmp_path)
    (tmp_path / 'efforts.csv').write_text('old\n')
    before = listing(tmp_path)
    result = subprocess.run([sys.executable, '-c', LIMITED, '--params-file', PLANAR,
                             str(tmp_path / 'motion.csv'), '--output',
                             str(tmp_path / 'efforts.csv'), '--output-bag',
                             str(tmp_path / 'bag'), '--plot', str(tmp_path / 'efforts.png')],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 1, result.stderr
    assert result.stderr == (f'torque_profile: error: --plot: {tmp_path / "efforts.png"}: '
                             'cannot write: File too large\n')
    assert listing(tmp_path) == before
    assert (tmp_path / 'efforts.csv').read_text() == 'old\n'


def test_all_outputs_are_written_when_nothing_fails(tmp_path, capsys):
    _motion(tmp_path)
    code = torque_profile.main(['--params-file', PLANAR, str(tmp_path / 'motion.csv'),
                                '--output', str(tmp_path / 'efforts.csv'), '--output-bag',
                                str(tmp_path / 'bag'), '--plot', str(tmp_path / 'efforts.png')])
    assert code == 0, capsys.readouterr().err
    assert {'efforts.csv', 'bag', 'efforts.png'} <= set(os.listdir(tmp_path))
    assert not [name for name in os.listdir(tmp_path) if name.endswith('.tmp')]


def test_identify_dynamics_checks_the_plot_format_first(tmp_path, capsys, monkeypatch):
    # It used to be found by matplotlib's savefig after the fit: a ValueError, a traceback.
    _no_long_work(monkeypatch, 'identify_dynamics')
    _motion(tmp_path)
    target = tmp_path / 'fit.bak'
    code = identify_dynamics.main(['--params-file', PLANAR, str(tmp_path / 'motion.csv'),
                                   '--plot', str(target)])
    assert code == 1
    err = capsys.readouterr().err
    assert err.startswith(f'identify_dynamics: error: --plot: {target}: the suffix chooses the '
                          'image format, got .bak; use one of .avif, ')
    assert err.count('\n') == 1
