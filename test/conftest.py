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
Settings shared by every test layer: the markers and the watchdog of DDS tests. Imports no ROS.

The layers: core/ (numerics against independent references), files/ (robot files, parameter
files, URDF), cli/ (the command-line tools, the README and doc/), node/ (the node over real
DDS; its conftest keeps DDS on this machine), packaging/ and lint/.
"""

import faulthandler

import pytest

WATCHDOG = 150.0  # [s] for one whole DDS test: beyond it the run stops with every thread's stack


def pytest_configure(config):
    config.addinivalue_line('markers', 'dds: talks over DDS (runs under the watchdog)')


@pytest.fixture(autouse=True)
def watchdog(request):
    """Stop the run with all stacks if a DDS test hangs (a blocked middleware call, say)."""
    if not request.node.get_closest_marker('dds'):
        yield
        return
    faulthandler.dump_traceback_later(WATCHDOG, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()
