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

"""The payload and the drives live: parameters, the payload topic, refusals, URDF link frames."""

import math
import time

from inverse_dynamics import inverse_dynamics, model_from_node_parameters
from inverse_dynamics.mathematics.model import make_payload, rpy_to_matrix, with_payload
from inverse_dynamics.testing import wait_for
from node_support import assert_answer, joint_state, RosoutLines, seed_parameters
import numpy as np
import pytest
from seed_case import Q, QD
from support import URDF_FIXTURES

pytestmark = pytest.mark.dds
ZERO = np.zeros(6)


def inertia_stamped(mass, com=(0.0, 0.0, 0.0), moments=(0.0, 0.0, 0.0), frame=''):
    from geometry_msgs.msg import InertiaStamped

    message = InertiaStamped()
    message.header.frame_id = frame
    message.inertia.m = float(mass)
    message.inertia.com.x, message.inertia.com.y, message.inertia.com.z = map(float, com)
    message.inertia.ixx, message.inertia.iyy, message.inertia.izz = map(float, moments)
    return message


def payload_publisher(probe):
    from geometry_msgs.msg import InertiaStamped
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    return probe.node.create_publisher(InertiaStamped, 'payload', QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))


def expected(**changes):
    return inverse_dynamics(model_from_node_parameters(seed_parameters(**changes)), Q, QD, ZERO)


def test_payload_by_parameters_changes_the_efforts_to_the_core_s(make_node):
    from rclpy.parameter import Parameter

    node, probe = make_node(seed_parameters(acceleration_source='zero'))
    probe.connect(joint_state())
    results = node.set_parameters_atomically([
        Parameter('payload.mass', value=1.2), Parameter('payload.com', value=[0.05, 0.0, 0.1])])
    assert results.successful, results.reason
    loaded = expected(**{'payload.mass': 1.2, 'payload.com': [0.05, 0.0, 0.1]})
    assert not np.allclose(loaded, expected(), atol=1e-3)
    assert_answer(probe.exchange(joint_state()), loaded)
    assert node.model.payload.mass == 1.2 and node.model.payload.frame == 'joint6'


def test_payload_topic_changes_the_efforts_and_the_parameters(make_node):
    node, probe = make_node(seed_parameters(acceleration_source='zero'))
    probe.connect(joint_state())
    publisher = payload_publisher(probe)
    publisher.publish(inertia_stamped(2.0, (0.1, 0.0, 0.0), (0.01, 0.02, 0.03), 'joint5'))
    assert wait_for(lambda: node.model.payload is not None)
    changes = {'payload.mass': 2.0, 'payload.com': [0.1, 0.0, 0.0], 'payload.joint': 'joint5',
               'payload.inertia.ixx': 0.01, 'payload.inertia.iyy': 0.02,
               'payload.inertia.izz': 0.03}
    assert_answer(probe.exchange(joint_state()), expected(**changes))
    assert node.get_parameter('payload.mass').value == 2.0
    assert node.get_parameter('payload.joint').value == 'joint5'
    values = {item.key: item.value for item in node.diagnostic_status().values}
    assert (values['payload.mass'], values['payload.frame']) == ('2', 'joint5')
    assert values['payload_topic.accepted'] == '1'


def test_the_same_payload_again_changes_nothing_and_logs_nothing(make_node):
    node, probe = make_node(seed_parameters(acceleration_source='zero'))
    log = RosoutLines(probe, node)
    probe.connect(joint_state())
    publisher = payload_publisher(probe)
    for count in range(1, 51):  # a gripper republishing its payload (the topic keeps 1)
        publisher.publish(inertia_stamped(2.0, (0.1, 0.0, 0.0), frame='joint5'))
        assert wait_for(lambda: node.statistics.payloads['accepted'] == count)
    publisher.publish(inertia_stamped(1.0, frame='joint5'))  # a change
    assert wait_for(lambda: node.statistics.payloads['accepted'] == 51)
    assert node.model.payload.mass == 1.0
    assert wait_for(lambda: len(log.containing('parameters changed: payload.')) >= 2)
    time.sleep(0.5)  # any third line would be on its way by now
    lines = [text for _, text in log.containing('parameters changed: payload.')]
    assert len(lines) == 2, lines
    assert 'payload.mass=2.0' in lines[0] and 'payload.mass=1.0' in lines[1]
    assert_answer(probe.exchange(joint_state()), expected(**{
        'payload.mass': 1.0, 'payload.joint': 'joint5'}))


BAD_PAYLOADS = {
    'negative mass': (inertia_stamped(-1.0), 'payload.mass: must be >= 0'),
    'not positive semi-definite': (inertia_stamped(1.0, moments=(1.0, -2.0, 1.0)),
                                   'payload.inertia: must be positive semi-definite'),
    'unknown frame': (inertia_stamped(1.0, frame='gripper'),
                      "payload.joint: 'gripper' is not a joint or link of the chain"),
    'non-finite': (inertia_stamped(1.0, com=(0.0, math.nan, 0.0)),
                   'payload.com: must be finite, got nan'),
}


@pytest.mark.parametrize('case', BAD_PAYLOADS)
def test_an_invalid_payload_is_refused_by_either_path_and_the_old_one_stays(make_node, case):
    from inverse_dynamics.node.configuration import payload_parameters
    from rclpy.parameter import Parameter

    message, reason = BAD_PAYLOADS[case]
    node, probe = make_node(seed_parameters(**{'acceleration_source': 'zero',
                                               'payload.mass': 0.5}))
    before = expected(**{'payload.mass': 0.5})
    probe.connect(joint_state())
    publisher = payload_publisher(probe)
    publisher.publish(message)
    assert wait_for(lambda: node._statistics.payloads['rejected'] == 1)
    # Messages in the meantime were all answered with the old payload.
    for _ in range(5):
        assert_answer(probe.exchange(joint_state()), before)
    assert node.get_parameter('payload.mass').value == 0.5
    # The same values by a parameter call: refused with the same reason.
    parameters = [Parameter(name, value=value)
                  for name, value in payload_parameters(message).items()]
    result = node.set_parameters_atomically(parameters)
    assert not result.successful
    assert reason in result.reason
    assert_answer(probe.exchange(joint_state()), before)


def test_friction_and_armature_are_live_parameters(make_node):
    from rclpy.parameter import Parameter

    node, probe = make_node(seed_parameters())
    probe.connect(joint_state(stamp_ns=10**9))
    changes = {'joint1.friction.viscous': 0.4, 'joint1.friction.coulomb': 1.5,
               'joint2.armature': 0.2}
    result = node.set_parameters_atomically([Parameter(name, value=value)
                                             for name, value in changes.items()])
    assert result.successful, result.reason
    qd2 = QD + 0.01
    answer = probe.exchange(joint_state(qd=qd2, stamp_ns=10**9 + 2_000_000))
    model = model_from_node_parameters(seed_parameters(**changes))
    assert_answer(answer, inverse_dynamics(model, Q, qd2, (qd2 - QD) / 0.002), qd=qd2,
                  command=inverse_dynamics(model, Q, qd2, np.zeros(6)))
    # include_friction switches the friction term off exactly.
    assert node.set_parameters([Parameter('include_friction', value=False)])[0].successful
    answer = probe.exchange(joint_state(qd=qd2, stamp_ns=10**9 + 4_000_000))
    assert_answer(answer, inverse_dynamics(model, Q, qd2, np.zeros(6), include_friction=False),
                  qd=qd2)


def test_a_payload_on_a_urdf_link_applies_its_offset(make_node):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String

    xml = (URDF_FIXTURES / 'drives.urdf').read_text()
    node, probe = make_node({'model_source': 'robot_description', 'acceleration_source': 'zero',
                             'include_friction': False})
    probe.node.create_publisher(String, 'robot_description', QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL)).publish(String(data=xml))
    assert wait_for(lambda: node.model is not None)
    payload_publisher(probe).publish(inertia_stamped(1.5, (0.0, 0.0, 0.05), (0.01, 0.02, 0.03),
                                                     'tool0'))
    assert wait_for(lambda: node.model.payload is not None)
    state = JointState(name=['elbow', 'shoulder'], position=[-0.7, 0.3], velocity=[1.0, 0.5])
    torques, _ = probe.connect(state)
    # The same body in elbow's frame: tool0 is 0.4 m along x and turned 90 degrees about y.
    rotation = rpy_to_matrix((0.0, math.pi / 2, 0.0))
    in_elbow = make_payload(node.model, 1.5, rotation @ [0.0, 0.0, 0.05] + [0.4, 0.0, 0.0],
                            rotation @ np.diag([0.01, 0.02, 0.03]) @ rotation.T, 'elbow')
    reference = with_payload(node.model, in_elbow)
    np.testing.assert_allclose(torques.effort, inverse_dynamics(
        reference, [0.3, -0.7], [0.5, 1.0], [0.0, 0.0], include_friction=False),
        rtol=0, atol=1e-9)
    assert node.get_parameter('payload.joint').value == 'tool0'
