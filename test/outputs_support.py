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

"""What the output tests share: a directory's whole listing, and runs without root's powers."""

import os
import shutil

import pytest


def listing(directory):
    """Return every path below ``directory``, relative, sorted (scratch directories too)."""
    return sorted(os.path.relpath(os.path.join(root, name), directory)
                  for root, directories, files in os.walk(directory)
                  for name in directories + files)


def unprivileged(command):
    """
    Return ``command`` so that it runs without the power to ignore file permissions.

    Root has that power (CAP_DAC_OVERRIDE), so a directory without write permission would not
    stop it; ``setpriv`` drops it from the bounding set, leaving the user as is.

    :param command: the argument list.
    :return: the argument list to run; the test is skipped as root without ``setpriv``.
    """
    if os.geteuid() != 0:
        return command
    setpriv = shutil.which('setpriv')
    if setpriv is None:
        pytest.skip('running as root without setpriv: permissions cannot be tested')
    return [setpriv, '--bounding-set=-dac_override,-dac_read_search', *command]
