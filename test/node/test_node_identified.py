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

"""A robot file written by identify_dynamics is the node's model, drives and friction included."""

import signal
import subprocess

from inverse_dynamics import (
    inverse_dynamics, inverse_dynamics_batch, load_model, model_from_parameters,
    model_to_parameters)
from inverse_dynamics.offline.csv_files import write_csv
from inverse_dynamics.offline.recording import read_recording
from inverse_dynamics.testing import Probe
from node_support import joint_state, START_TIMEOUT
import numpy as np
import pytest
from support import CONFIG, console_script

pytestmark = pytest.mark.dds
PLANAR = str(CONFIG / 'planar_2r.yaml')


def _identify(directory):
    """Excite the planar arm, simulate a heavier one with drives, identify it; return the file."""
    excitation, measured = directory / 'excitation.csv', directory / 'measured.csv'
    output = directory / 'identified.yaml'
    tool = console_script('identify_dynamics')
    excited = subprocess.run([tool, '--params-file', PLANAR, '--excite', str(excitation),
                              '--duration', '30', '--rate', '50'],
                             capture_output=True, text=True, timeout=300)
    assert excited.returncode == 0, excited.stderr
    tree = model_to_parameters(load_model(PLANAR))
    tree['elbow']['mass'] = 1.8
    for name in ('shoulder', 'elbow'):
        tree[name]['armature'] = 0.05
        tree[name]['friction'] = {'viscous': 0.3, 'coulomb': 0.4}
    true = model_from_parameters(tree, 'true robot')
    recording = read_recording(excitation, true.joint_names)
    tau = inverse_dynamics_batch(true, recording.position, recording.velocity,
                                 recording.acceleration)
    tau += np.random.default_rng(3).normal(scale=0.05, size=tau.shape)
    write_csv(measured, recording.time,
              {**{f'position.{name}': recording.position[:, i]
                  for i, name in enumerate(true.joint_names)},
               **{f'effort.{name}': tau[:, i] for i, name in enumerate(true.joint_names)}})
    identified = subprocess.run([tool, '--params-file', PLANAR, str(measured), '--output',
                                 str(output)], capture_output=True, text=True, timeout=300)
    assert identified.returncode == 0, identified.stderr
    return output, true


def test_the_node_runs_an_identified_robot_file(ros, tmp_path, node_process):
    output, true = _identify(tmp_path)
    model = load_model(output)
    assert min(joint.viscous_friction for joint in model.joints) > 0.0
    process = node_process('--params-file', str(output), '-p', 'acceleration_source:=zero')
    q, qd = np.array([0.3, -0.7]), np.array([0.4, -0.2])
    probe = Probe(ros, process.namespace)
    try:
        torques, commands = probe.connect(
            joint_state(q, qd, order=('elbow', 'shoulder'), joints=model.joint_names),
            timeout=START_TIMEOUT)
    finally:
        probe.destroy()
    expected = inverse_dynamics(model, q, qd, np.zeros(2))
    assert tuple(torques.name) == model.joint_names
    np.testing.assert_allclose(torques.effort, expected, rtol=0, atol=1e-9)
    np.testing.assert_allclose(commands.data, expected, rtol=0, atol=1e-9)
    # and it is the robot that made the data, to the noise (the prior is not)
    np.testing.assert_allclose(expected, inverse_dynamics(true, q, qd, np.zeros(2)), atol=0.05)
    assert not np.allclose(expected, inverse_dynamics(load_model(PLANAR), q, qd, np.zeros(2)),
                           atol=0.05)
    process.process.send_signal(signal.SIGINT)
    assert process.wait() == 0
    assert 'default robot' not in process.output
