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
Wrong types for the node: refused live with a reason naming the key, and at start-up in one line.

The live part of the type table (test/wrong_types.py) goes to one running node as `ros2 param
set` would send it (``set_parameters``): each change is refused with a one-line reason that
names the parameter, the configuration in use stays, and the node goes on answering. A few
robot files of the table start the node's program: exit 1 with load_model's line.
"""

import math

from inverse_dynamics import ConfigError, inverse_dynamics, load_model, model_from_node_parameters
from inverse_dynamics.testing import Probe, start_node
import numpy as np
import pytest
from wrong_types import case_ids, flat_base, LIVE_CASES, QOS, robot_file

pytestmark = pytest.mark.dds
Q, QD = np.array([0.3, -0.4]), np.array([0.5, 0.2])


def _state(stamp_ns):
    from sensor_msgs.msg import JointState

    message = JointState(name=['elbow', 'shoulder'], position=[Q[1], Q[0]],
                         velocity=[QD[1], QD[0]])
    message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp_ns, 10**9)
    return message


@pytest.fixture(scope='module')
def running(ros):
    """Yield (node, probe) of one node on the table's robot, for every case of the module."""
    node = start_node(ros, dict(flat_base(), acceleration_source='zero'))
    probe = Probe(ros, node.get_namespace())
    yield node, probe
    probe.destroy()
    ros.remove(node)


def _expected():
    return inverse_dynamics(model_from_node_parameters(flat_base()), Q, QD, np.zeros(2))


def test_the_node_answers_before_the_table(running):
    node, probe = running
    torques, _ = probe.connect(_state(10**9))
    np.testing.assert_allclose(torques.effort, _expected(), rtol=0, atol=1e-9)


@pytest.mark.parametrize('key, label, value', LIVE_CASES, ids=case_ids(LIVE_CASES))
def test_a_live_change_of_the_wrong_type_is_refused_naming_the_key(running, key, label, value):
    from rclpy.parameter import Parameter

    node, _ = running
    before = node.configuration
    previous = node.get_parameter(key).value
    parameter = (Parameter(key, Parameter.Type.NOT_SET) if value is None
                 else Parameter(key, value=value))
    result = node.set_parameters([parameter])[0]
    assert not result.successful
    reason = result.reason
    assert '\n' not in reason
    # Ours: '<node>: <key>: must ...' ('<key>: cannot be deleted'); rclpy's for the read-only
    # ones: '...parameter: <key>.'
    assert (f': {key}: ' in reason or reason.startswith(f'{key}: ')
            or reason.endswith(f': {key}.')), reason
    assert 'Error' not in reason, reason  # no exception's name: a check refused it
    assert node.configuration is before
    current = node.get_parameter(key).value
    assert current == previous or (isinstance(current, float) and math.isnan(current)
                                   and math.isnan(previous))


def test_the_node_answers_after_the_table_with_the_same_efforts(running):
    node, probe = running
    torques, _ = probe.exchange(_state(2 * 10**9))
    np.testing.assert_allclose(torques.effort, _expected(), rtol=0, atol=1e-9)
    assert node.statistics.published >= 2


@pytest.mark.parametrize('key, value', [
    ('joints', 6), ('joints', [['shoulder'], ['elbow']]), ('payload', {}),
    ('shoulder.mass', {}), ('use_sim_time', 6), (f'{QOS}.depth', 'abc'),
    (f'{QOS}.reliability', 'sometimes'), ('velocity_source', 6),
])
def test_the_node_program_refuses_the_file_as_load_model_does(tmp_path, node_process, key,
                                                              value):
    path = robot_file(tmp_path / 'robot.yaml', key, value)
    with pytest.raises(ConfigError) as raised:
        load_model(path)
    process = node_process('--params-file', str(path))
    assert process.wait() == 1
    lines = [line for line in process.output.splitlines() if not line.startswith('[')]
    assert lines == [f'inverse_dynamics_node: error: {raised.value}'], process.output
    assert 'Traceback' not in process.output
