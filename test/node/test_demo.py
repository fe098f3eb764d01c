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

"""`make demo`'s script end to end: node subprocess, DDS, echo, summary, clean stop."""

import os
from pathlib import Path
import signal
import subprocess
import sys

from inverse_dynamics.testing import unique_namespace

ROOT = Path(__file__).resolve().parents[2]


def test_demo_reproduces_the_seed_tau_and_stops_the_node_cleanly():
    # node/conftest.py has put ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and ROS_DOMAIN_ID in the
    # environment that the demo and its node inherit; a namespace of its own keeps other runs
    # on the same domain off its topics.
    process = subprocess.Popen(
        [sys.executable, str(ROOT / 'scripts' / 'demo.py'), '--namespace', unique_namespace()],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        stdout, stderr = process.communicate(timeout=180)
    finally:
        if process.poll() is None:  # the demo hung: stop it and its node (one session)
            os.killpg(process.pid, signal.SIGKILL)
            process.communicate()
    assert process.returncode == 0, stdout + stderr
    assert 'Summary: 11/11 torque messages received.' in stdout
    assert 'tau = [7.7023, 3.7665, 0.4200, 0.0091, 0.0086, 0.0010]' in stdout
    assert stdout.count('name: [joint1, joint2, joint3, joint4, joint5, joint6]') == 11
    assert 'Stopped the node (exit code 0).' in stdout


def test_demo_shows_the_nodes_first_start_compile_as_it_happens(tmp_path):
    # A new install: numba's cache is empty, the node compiles its joint_states path and says
    # so, and the demo passes its lines on before the node is up instead of waiting silently.
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    result = subprocess.run(
        [sys.executable, str(ROOT / 'scripts' / 'demo.py'), '--namespace', unique_namespace()],
        capture_output=True, text=True, env=env, timeout=180)
    assert result.returncode == 0, result.stdout + result.stderr
    lines = result.stdout.splitlines()
    up = next(number for number, line in enumerate(lines) if line.startswith('Node is up.'))
    shown = [line.split(']: ', 1)[1] for line in lines[:up] if line.startswith('  node: [INFO]')]
    compiling = [line for line in shown if not line.startswith('  ... still compiling')]
    assert compiling[:5] == [
        'compiling numba kernels (first run only: cached on disk afterwards): 3 for joint '
        'states ...',
        '  1/3 gather_finite (joint states)',
        '  2/3 _saturated_rnea (joint states)',
        '  3/3 _difference (joint states)',
        compiling[4]]
    assert compiling[4].startswith('  compiled 3 kernels in ')
    assert 'Summary: 11/11 torque messages received.' in result.stdout
