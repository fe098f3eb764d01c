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
Output files, checked before the work and written all or none.

A program names its outputs first, in an :class:`Outputs` set: :meth:`Outputs.add` checks each
path at once by creating a private scratch directory next to it, so that a missing or unwritable
directory, or a path that is a directory, is an error before any long computation. Each writer
then writes its output under its own name inside that scratch directory (so that a bag's file
names and a plot's suffix are the final ones), and :meth:`Outputs.commit` renames them all into
place at the end; if anything fails before or during the renames, the outputs already renamed
are taken back (a replaced file is restored) and every scratch directory is removed. The writers
(:func:`write_output`, :func:`write_atomically`, :func:`write_text_file`, and the CSV, bag and
plot writers built on them) write into the scratch directory of the :class:`Outputs` set in use
for their path; outside one they form a set of one output.

Every error names the full path and the reason in one line:
``[<option>: ]<path>: cannot write: <reason>``, for example ``--plot: /data/out/plot.png:
cannot write: the directory /data/out does not exist``.
"""

import contextvars
from dataclasses import dataclass
import os
import shutil
import tempfile
from typing import Dict, Optional

from inverse_dynamics.mathematics.model import ConfigError

MATPLOTLIB_HINT = ('plotting needs the Python package matplotlib: pip install matplotlib (or '
                   'run make in the inverse_dynamics repository)')
# The Outputs set whose scratch directories the writers use (None: each write is its own set).
_ACTIVE: contextvars.ContextVar = contextvars.ContextVar('outputs', default=None)
_PREVIOUS = '.previous'  # a hard link to the file an output replaces, to restore it on failure


def one_line(error) -> str:
    """Return an exception's text on one line (its type's name if it has none)."""
    return ' '.join(str(error).split()) or type(error).__name__


def _error(path: str, reason: str, option: Optional[str] = None) -> ConfigError:
    prefix = f'{option}: ' if option else ''
    return ConfigError(f'{prefix}{os.path.abspath(path)}: cannot write: {reason}')


def write_error(path: str, error: OSError, option: Optional[str] = None) -> ConfigError:
    """
    Return the one-line error of an output that the operating system refused.

    :param path: the output.
    :param error: what the system call raised.
    :param option: the command-line option that named the output, if any.
    :return: ``[<option>: ]<full path>: cannot write: <reason>``.
    """
    return _error(path, error.strerror or one_line(error), option)


def output_problem(path: str, directory: bool = False) -> str:
    """
    Return why ``path`` cannot be created as an output, as far as can be told before writing.

    :param path: the output, absolute.
    :param directory: whether the output is a directory (a bag), which never replaces anything.
    :return: the reason, or '' when nothing speaks against it.
    """
    parent = os.path.dirname(path)
    if not os.path.isdir(parent):
        if os.path.lexists(parent):
            return f'{parent} is not a directory'
        return f'the directory {parent} does not exist'
    if directory and os.path.lexists(path):
        return 'it exists already; choose a new name (a directory is never replaced)'
    if not directory and os.path.isdir(path):
        return 'it is a directory'
    return ''


def plot_format(path, option: str = '--plot') -> str:
    """
    Return the image format that a plot's suffix chooses, checking that matplotlib can write it.

    :param path: the image file (``.png``, ``.svg``, ``.pdf``, ...).
    :param option: the command-line option that names it, for messages.
    :return: the format (the suffix without its dot, lower case).
    :raises ConfigError: if matplotlib is missing or does not know the suffix.
    """
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as error:
        raise ConfigError(f'{option}: {MATPLOTLIB_HINT}') from error
    supported = FigureCanvasAgg(Figure()).get_supported_filetypes()
    suffix = os.path.splitext(os.fspath(path))[1].lower().lstrip('.')
    if suffix not in supported:
        known = ', '.join(f'.{name}' for name in sorted(supported))
        got = f'.{suffix}' if suffix else 'no suffix'
        raise ConfigError(f'{option}: {os.fspath(path)}: the suffix chooses the image format, '
                          f'got {got}; use one of {known}')
    return suffix


@dataclass
class _Output:
    target: str  # absolute
    option: Optional[str]
    directory: bool
    scratch: str  # the private directory next to the target
    written: bool = False

    @property
    def temporary(self) -> str:
        return os.path.join(self.scratch, os.path.basename(self.target))


class Outputs:
    """
    The outputs of one run: checked at once, written into scratch directories, renamed together.

    Use it as a context manager: the writers called inside the ``with`` block write into the
    scratch directories of the outputs added, and leaving the block without :meth:`commit`
    (an error, an interrupt) removes them, so that nothing is written.
    """

    def __init__(self):
        """Start with no outputs."""
        self._outputs: Dict[str, _Output] = {}
        self._token = None

    def __enter__(self) -> 'Outputs':
        """Make this set the one the writers use."""
        self._token = _ACTIVE.set(self)
        return self

    def __exit__(self, *exception):
        """Remove whatever was not committed; let any exception pass."""
        _ACTIVE.reset(self._token)
        self.discard()
        return False

    def add(self, path, option: Optional[str] = None, directory: bool = False) -> str:
        """
        Check an output now and reserve its scratch directory.

        :param path: the file (or, with ``directory``, the directory) to write.
        :param option: the command-line option that names it, for messages.
        :param directory: whether the output is a directory (a bag), which must not exist.
        :return: the absolute path.
        :raises ConfigError: ``[<option>: ]<path>: cannot write: <reason>``.
        """
        target = os.path.abspath(os.fspath(path))
        taken = self._outputs.get(target)
        if taken is not None:
            raise _error(target, f'it is also the output of {taken.option or "another"}', option)
        problem = output_problem(target, directory)
        if problem:
            raise _error(target, problem, option)
        parent, base = os.path.split(target)
        try:
            scratch = tempfile.mkdtemp(prefix=f'.{base}.', suffix='.tmp', dir=parent)
        except OSError as error:
            raise write_error(target, error, option) from error
        self._outputs[target] = _Output(target, option, directory, scratch)
        return target

    def _reserved(self, target: str) -> Optional[_Output]:
        return self._outputs.get(target)

    def commit(self):
        """
        Rename every output into place, or none.

        :raises ConfigError: if an output was not written or cannot be renamed; the outputs
            renamed before it are taken back (a file they replaced is restored).
        """
        done = []
        try:
            for output in self._outputs.values():
                if not output.written:
                    raise _error(output.target, 'nothing was written to it (a bug)',
                                 output.option)
                previous = None
                if not output.directory and os.path.lexists(output.target):
                    previous = os.path.join(output.scratch, _PREVIOUS)
                    try:
                        os.link(output.target, previous, follow_symlinks=False)
                    except OSError:
                        previous = None  # no hard links here: the old file cannot come back
                try:
                    (os.rename if output.directory else os.replace)(output.temporary,
                                                                    output.target)
                except OSError as error:
                    raise write_error(output.target, error, output.option) from error
                done.append((output, previous))
        except BaseException:
            for output, previous in reversed(done):
                try:
                    if previous is not None:
                        os.replace(previous, output.target)
                    else:
                        remove_quietly(output.target)
                except OSError:
                    pass  # the error that stopped the renames says more
            raise
        finally:
            self.discard()

    def discard(self):
        """Remove every scratch directory (and what was written into it)."""
        for output in self._outputs.values():
            shutil.rmtree(output.scratch, ignore_errors=True)
        self._outputs.clear()


def write_output(path, write, directory: bool = False, errors=()) -> None:
    """
    Write one output through ``write(temporary)``, into the :class:`Outputs` set in use.

    Inside a ``with Outputs()`` block that added ``path``, the output is written into its
    scratch directory and renamed by :meth:`Outputs.commit`; otherwise it is checked, written
    and renamed here, on its own.

    :param path: the output file (or directory).
    :param write: a function of the temporary path (same name, in a private directory) that
        creates the output there.
    :param directory: whether the output is a directory (a bag), which must not exist.
    :param errors: further exception types by which ``write`` reports a failed write (a
        library's own), reported like an ``OSError``.
    :raises ConfigError: ``<path>: cannot write: <reason>`` (with the option of the set).
    """
    target = os.path.abspath(os.fspath(path))
    active = _ACTIVE.get()
    output = None if active is None else active._reserved(target)
    if output is None:
        with Outputs() as outputs:
            outputs.add(target, directory=directory)
            write_output(target, write, directory, errors)
            outputs.commit()
        return
    try:
        write(output.temporary)
    except OSError as error:
        raise write_error(target, error, output.option) from error
    except tuple(errors) as error:
        raise _error(target, one_line(error), output.option) from error
    output.written = True


def write_atomically(path, write) -> None:
    """
    Write one file through ``write(stream)``, a binary stream, whole or not at all.

    :param path: the file to create or replace.
    :param write: a function that writes the content to the open binary stream.
    :raises ConfigError: ``<path>: cannot write: <reason>``.
    """
    def to_file(temporary):
        with open(temporary, 'wb') as stream:
            write(stream)

    write_output(path, to_file)


def write_text_file(path, text: str) -> None:
    """
    Write ``text`` (UTF-8) to ``path``, whole or not at all.

    :param path: the file to create or replace.
    :param text: its content.
    :raises ConfigError: with the full path and the reason when it cannot be written.
    """
    write_atomically(path, lambda stream: stream.write(text.encode('utf-8')))


def remove_quietly(path: str) -> None:
    """Remove a file or a directory tree if it is there."""
    try:
        if os.path.isdir(path) and not os.path.islink(path):
            shutil.rmtree(path)
        else:
            os.remove(path)
    except FileNotFoundError:
        pass
