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
Output files, written whole or not at all: a temporary sibling, then a rename.

The error of a failed write names the full path and the reason, in one line.
"""

import os
import shutil
import uuid

from inverse_dynamics.mathematics.model import ConfigError


def write_error(path: str, error: OSError) -> ConfigError:
    reason = error.strerror or one_line(error)
    return ConfigError(f'{os.path.abspath(path)}: cannot write: {reason}')


def temporary_sibling(path: str) -> str:
    directory, base = os.path.split(os.path.abspath(path))
    return os.path.join(directory, f'.{base}.{uuid.uuid4().hex[:12]}.tmp')


def write_atomically(path: str, write) -> None:
    temporary = temporary_sibling(path)
    try:
        descriptor = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    except OSError as error:
        raise write_error(path, error) from error
    try:
        with open(descriptor, 'wb') as stream:
            write(stream)
        os.replace(temporary, path)
    except OSError as error:
        remove_quietly(temporary)
        raise write_error(path, error) from error
    except BaseException:
        remove_quietly(temporary)
        raise


def remove_quietly(path: str) -> None:
    try:
        if os.path.isdir(path) and not os.path.islink(path):
            shutil.rmtree(path)
        else:
            os.remove(path)
    except FileNotFoundError:
        pass


def one_line(error) -> str:
    return ' '.join(str(error).split()) or type(error).__name__
