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
Outputs checked first and written all or none (inverse_dynamics.offline.outputs).

What each problem is called, that a set of outputs appears whole or not at all (also when a
rename fails halfway, when the replaced file comes back), and that nothing is left behind.
"""

import os
import subprocess
import sys

from inverse_dynamics import ConfigError
from inverse_dynamics.offline import outputs as outputs_module
from inverse_dynamics.offline.outputs import Outputs, write_output, write_text_file
from outputs_support import listing, unprivileged
import pytest


def _make_directory(path):
    os.mkdir(path)
    with open(os.path.join(path, 'inside.txt'), 'w') as stream:
        stream.write('x')


def test_a_set_of_outputs_appears_at_commit_and_leaves_nothing_else(tmp_path):
    with Outputs() as outputs:
        for name in ('a.yaml', 'b.txt'):
            outputs.add(tmp_path / name, f'--{name[0]}')
        outputs.add(tmp_path / 'bag', '--bag', directory=True)
        write_text_file(tmp_path / 'a.yaml', 'a: 1\n')
        write_text_file(tmp_path / 'b.txt', 'b\n')
        write_output(tmp_path / 'bag', _make_directory, directory=True)
        assert not (tmp_path / 'a.yaml').exists() and not (tmp_path / 'bag').exists()
        outputs.commit()
    assert listing(tmp_path) == ['a.yaml', 'b.txt', 'bag', 'bag/inside.txt']
    assert (tmp_path / 'a.yaml').read_text() == 'a: 1\n'


def test_an_error_before_the_commit_writes_none_and_removes_the_scratch(tmp_path):
    (tmp_path / 'a.yaml').write_text('old\n')
    with pytest.raises(RuntimeError):
        with Outputs() as outputs:
            outputs.add(tmp_path / 'a.yaml')
            outputs.add(tmp_path / 'b.yaml')
            write_text_file(tmp_path / 'a.yaml', 'new\n')
            raise RuntimeError('the work failed')
    assert listing(tmp_path) == ['a.yaml']
    assert (tmp_path / 'a.yaml').read_text() == 'old\n'


def test_a_rename_that_fails_halfway_takes_the_first_back(tmp_path, monkeypatch):
    (tmp_path / 'first.yaml').write_text('old first\n')
    real_replace = os.replace

    def replace(source, target):
        if os.path.basename(target) == 'second.yaml':
            raise OSError(28, 'No space left on device')
        real_replace(source, target)

    with Outputs() as outputs:
        for name in ('first.yaml', 'second.yaml', 'third.yaml'):
            outputs.add(tmp_path / name, '--out')
            write_text_file(tmp_path / name, f'new {name}\n')
        monkeypatch.setattr(outputs_module.os, 'replace', replace)
        with pytest.raises(ConfigError) as raised:
            outputs.commit()
    assert str(raised.value) == (f'--out: {tmp_path / "second.yaml"}: cannot write: No space '
                                 'left on device')
    assert listing(tmp_path) == ['first.yaml']
    assert (tmp_path / 'first.yaml').read_text() == 'old first\n'


def test_a_new_output_renamed_before_the_failure_is_removed(tmp_path, monkeypatch):
    def rename(source, target):
        raise OSError(5, 'Input/output error')

    with Outputs() as outputs:
        outputs.add(tmp_path / 'new.yaml')
        outputs.add(tmp_path / 'bag', directory=True)
        write_text_file(tmp_path / 'new.yaml', 'x\n')
        write_output(tmp_path / 'bag', _make_directory, directory=True)
        monkeypatch.setattr(outputs_module.os, 'rename', rename)
        with pytest.raises(ConfigError, match=r'bag: cannot write: Input/output error$'):
            outputs.commit()
    assert listing(tmp_path) == []


@pytest.mark.parametrize('make, name, directory, reason', [
    (lambda tmp: None, 'missing/out.csv', False, 'the directory {tmp}/missing does not exist'),
    (lambda tmp: (tmp / 'file.txt').write_text('x'), 'file.txt/out.csv', False,
     '{tmp}/file.txt is not a directory'),
    (lambda tmp: (tmp / 'taken').mkdir(), 'taken', False, 'it is a directory'),
    (lambda tmp: (tmp / 'taken').mkdir(), 'taken', True,
     'it exists already; choose a new name (a directory is never replaced)'),
    (lambda tmp: (tmp / 'taken').write_text('x'), 'taken', True,
     'it exists already; choose a new name (a directory is never replaced)'),
])
def test_each_problem_is_named_when_the_output_is_added(tmp_path, make, name, directory,
                                                        reason):
    make(tmp_path)
    before = listing(tmp_path)
    with Outputs() as outputs:
        with pytest.raises(ConfigError) as raised:
            outputs.add(tmp_path / name, '--output', directory)
    assert str(raised.value) == (f'--output: {tmp_path / name}: cannot write: '
                                 f'{reason.format(tmp=tmp_path)}')
    assert listing(tmp_path) == before


def test_one_path_cannot_be_two_outputs(tmp_path):
    with Outputs() as outputs:
        outputs.add(tmp_path / 'out.png', '--output')
        with pytest.raises(ConfigError) as raised:
            outputs.add(tmp_path / 'out.png', '--plot')
    assert str(raised.value) == (f'--plot: {tmp_path / "out.png"}: cannot write: it is also '
                                 'the output of --output')
    assert listing(tmp_path) == []


def test_a_relative_path_is_named_in_full(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError) as raised:
        write_text_file(os.path.join('no', 'x.yaml'), 'x\n')
    assert str(raised.value) == (f'{tmp_path / "no" / "x.yaml"}: cannot write: the directory '
                                 f'{tmp_path / "no"} does not exist')


WRITE = """
import sys
from inverse_dynamics import ConfigError
from inverse_dynamics.offline.outputs import write_text_file
try:
    write_text_file(sys.argv[1], 'x: 1\\n')
except ConfigError as error:
    print(error)
"""


def test_an_unwritable_directory_is_named_with_the_system_s_reason(tmp_path):
    locked = tmp_path / 'locked'
    locked.mkdir()
    locked.chmod(0o555)
    try:
        result = subprocess.run(unprivileged([sys.executable, '-c', WRITE,
                                              str(locked / 'x.yaml')]),
                                capture_output=True, text=True, timeout=120)
    finally:
        locked.chmod(0o755)
    assert result.returncode == 0, result.stderr
    assert result.stdout == f'{locked / "x.yaml"}: cannot write: Permission denied\n'
    assert listing(locked) == []
