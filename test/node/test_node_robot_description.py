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

"""model_source robot_description: the model comes from a URDF on the robot_description topic."""

from inverse_dynamics import inverse_dynamics, model_to_parameters
from inverse_dynamics.robot_files.urdf import model_from_urdf
from inverse_dynamics.testing import wait_for
from node_support import RosoutLines
import numpy as np
import pytest

pytestmark = pytest.mark.dds
GRAVITY = (0.0, 0.0, -9.81)
ARM = """<?xml version="1.0"?>
<robot name="small_arm">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="50" lower="-3" upper="3" velocity="2"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="{upper_mass}"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="upper"/>
    <child link="carriage"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="100" lower="0" upper="0.2" velocity="1"/>
  </joint>
  <link name="carriage">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="wrist" type="continuous">
    <parent link="carriage"/>
    <child link="hand"/>
    <origin xyz="0.05 0 0" rpy="0 0.2 0.3"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="hand">
    <inertial>
      <origin xyz="0.05 0.01 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="finger_mount" type="fixed">
    <parent link="hand"/>
    <child link="finger"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
  </joint>
  <link name="finger">
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
</robot>
"""
Q = {'shoulder': 0.4, 'slide': 0.12, 'wrist': -0.7}
QD = {'shoulder': 0.3, 'slide': -0.05, 'wrist': 1.2}


def arm(upper_mass=2.0):
    return ARM.format(upper_mass=upper_mass)


def joint_state(names=('wrist', 'unrelated', 'shoulder', 'slide'), stamp_ns=1_000_000_000):
    from sensor_msgs.msg import JointState

    message = JointState()
    message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp_ns, 10**9)
    message.name = list(names)
    message.position = [Q.get(name, 9.0) for name in names]
    message.velocity = [QD.get(name, 9.0) for name in names]
    return message


def expected_efforts(model):
    q = np.array([Q[name] for name in model.joint_names])
    qd = np.array([QD[name] for name in model.joint_names])
    return inverse_dynamics(model, q, qd, np.zeros(model.dof))


def description_publisher(probe, matched=True):
    """Return a function publishing a URDF, latched (after the node's subscription matched)."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    publisher = probe.node.create_publisher(String, 'robot_description', QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    assert not matched or wait_for(lambda: publisher.get_subscription_count() > 0)

    def publish(xml):
        publisher.publish(String(data=xml))
    return publish


PARAMETERS = {'model_source': 'robot_description', 'acceleration_source': 'zero',
              'gravity': list(GRAVITY)}


def test_robot_description_model_replaces_and_keeps(make_node):
    from rclpy.parameter import Parameter

    node, probe = make_node(PARAMETERS)
    assert node.model is None
    # Before any description: dropped and counted as no_model, nothing published.
    assert wait_for(lambda: probe.publisher.get_subscription_count() > 0)
    assert wait_for(lambda: probe.publisher.publish(joint_state())
                    or dict(node.statistics.drops)['no_model'] >= 1)
    assert probe.counts() == (0, 0)

    publish = description_publisher(probe)
    publish(arm())
    assert wait_for(lambda: node.model is not None)
    expected = model_from_urdf(arm(), None, None, gravity=GRAVITY, source='robot_description')
    assert node.model.joint_names == ('shoulder', 'slide', 'wrist')
    assert model_to_parameters(node.model) == model_to_parameters(expected)
    torques, commands = probe.connect(joint_state())
    assert tuple(torques.name) == expected.joint_names
    np.testing.assert_allclose(torques.effort, expected_efforts(expected), rtol=0, atol=1e-9)
    np.testing.assert_allclose(commands.data, expected_efforts(expected), rtol=0, atol=1e-9)

    # A new description replaces the model.
    publish(arm(upper_mass=3.0))
    assert wait_for(lambda: dict(node.statistics.descriptions)['accepted'] == 2)
    heavier = model_from_urdf(arm(3.0), None, None, gravity=GRAVITY, source='robot_description')
    torques, _ = probe.exchange(joint_state())
    np.testing.assert_allclose(torques.effort, expected_efforts(heavier), rtol=0, atol=1e-9)
    assert not np.allclose(expected_efforts(heavier), expected_efforts(expected))

    # An invalid one is rejected and the model stays.
    for bad in ('<robot name="broken"><link name="a"/>', arm(upper_mass=-1.0)):
        rejected = dict(node.statistics.descriptions)['rejected']
        publish(bad)
        assert wait_for(lambda: dict(node.statistics.descriptions)['rejected'] == rejected + 1)
        torques, _ = probe.exchange(joint_state())
        np.testing.assert_allclose(torques.effort, expected_efforts(heavier), rtol=0,
                                   atol=1e-9)

    # gravity and tip_link are live: the last good description is converted again.
    flipped = [0.0, 0.0, 9.81]
    assert node.set_parameters([Parameter('gravity', value=flipped)])[0].successful
    torques, _ = probe.exchange(joint_state())
    np.testing.assert_allclose(torques.effort, expected_efforts(model_from_urdf(
        arm(3.0), None, None, gravity=flipped)), rtol=0, atol=1e-9)
    assert node.set_parameters([Parameter('tip_link', value='carriage')])[0].successful
    torques, _ = probe.exchange(joint_state())
    short = model_from_urdf(arm(3.0), None, 'carriage', gravity=flipped)
    assert tuple(torques.name) == ('shoulder', 'slide')
    np.testing.assert_allclose(torques.effort, expected_efforts(short), rtol=0, atol=1e-9)
    result = node.set_parameters([Parameter('tip_link', value='no_such_link')])[0]
    assert not result.successful
    assert 'no_such_link' in result.reason
    assert node.get_parameter('tip_link').value == 'carriage'


def test_latched_description_reaches_a_late_node(ros):
    from inverse_dynamics.testing import Probe, start_node, unique_namespace

    namespace = unique_namespace()
    probe = Probe(ros, namespace)
    try:
        description_publisher(probe, matched=False)(arm())
        node = start_node(ros, PARAMETERS, namespace=namespace)
        try:
            assert wait_for(lambda: node.model is not None)
            torques, _ = probe.connect(joint_state())
            expected = model_from_urdf(arm(), gravity=GRAVITY)
            np.testing.assert_allclose(torques.effort, expected_efforts(expected), rtol=0,
                                       atol=1e-9)
        finally:
            ros.remove(node)
    finally:
        probe.destroy()


@pytest.mark.parametrize('gravity', [[0.0, 0.0], [0.0, float('nan'), 0.0], '123'])
def test_bad_gravity_is_rejected(make_node, gravity):
    from rclpy.parameter import Parameter

    node, _ = make_node(PARAMETERS)
    result = node.set_parameters([Parameter('gravity', value=gravity)])[0]
    assert not result.successful
    assert 'gravity' in result.reason


def test_the_nodes_topics_are_those_its_help_lists(make_node):
    # inverse_dynamics_node --help lists options.TOPICS without importing ROS: they must be the
    # node's own endpoints (here with every optional one, robot_description included).
    from inverse_dynamics.node.options import TOPICS

    node, _ = make_node(PARAMETERS)
    namespace = node.get_namespace().rstrip('/')

    def resolved(name):
        return name if name.startswith('/') else f'{namespace}/{name}'

    def endpoints(kind):
        return {(endpoint.topic_name, endpoint.msg_type.__module__.split('.')[0] + '/'
                 + endpoint.msg_type.__name__) for endpoint in getattr(node, kind)}

    listed = {(resolved(topic.name), topic.message_type, topic.subscribed) for topic in TOPICS}
    own = {(name, kind, True) for name, kind in endpoints('subscriptions')}
    own |= {(name, kind, False) for name, kind in endpoints('publishers')}
    own -= {('/parameter_events', 'rcl_interfaces/ParameterEvent', False),
            ('/rosout', 'rcl_interfaces/Log', False)}  # every node's
    assert own == listed


def test_collision_thresholds_are_parameters_of_the_urdfs_joints(make_node):
    from rclpy.parameter import Parameter

    node, probe = make_node(dict(PARAMETERS, external_torques=True,
                                 **{'shoulder.collision_threshold': 2.5}))
    assert node.get_parameter('shoulder.collision_threshold').value == 2.5
    assert not node.has_parameter('slide.collision_threshold')  # no URDF yet: no joints
    publish = description_publisher(probe)
    publish(arm())
    assert wait_for(lambda: dict(node.statistics.descriptions)['accepted'] == 1)
    # The given one applies; every other joint of the URDF gets one at 0 (does not trigger).
    np.testing.assert_array_equal(node.model.collision_thresholds, [2.5, 0.0, 0.0])
    assert node.get_parameter('slide.collision_threshold').value == 0.0
    assert node.get_parameter('wrist.collision_threshold').value == 0.0
    # Live, validated with the model like every model parameter.
    assert node.set_parameters([Parameter('wrist.collision_threshold', value=0.75)])[0].successful
    np.testing.assert_array_equal(node.model.collision_thresholds, [2.5, 0.0, 0.75])
    result = node.set_parameters([Parameter('slide.collision_threshold', value=-1.0)])[0]
    assert not result.successful
    assert 'slide.collision_threshold: must be >= 0.0, got -1.0' in result.reason
    # A new URDF without the wrist: refused while the wrist has a threshold (it would go
    # unwatched), the model stays; accepted once that threshold is 0, the others kept.
    shorter = arm(upper_mass=3.0).replace('type="continuous"', 'type="fixed"')
    publish(shorter)
    assert wait_for(lambda: dict(node.statistics.descriptions)['rejected'] == 1)
    assert node.model.joint_names == ('shoulder', 'slide', 'wrist')
    assert node.set_parameters([Parameter('wrist.collision_threshold', value=0.0)])[0].successful
    publish(shorter)
    assert wait_for(lambda: dict(node.statistics.descriptions)['accepted'] == 2)
    assert node.model.joint_names == ('shoulder', 'slide')
    np.testing.assert_array_equal(node.model.collision_thresholds, [2.5, 0.0])
    torques, _ = probe.connect(joint_state())
    assert tuple(torques.name) == ('shoulder', 'slide')


@pytest.mark.parametrize('threshold, message', [
    ({'elbow.collision_threshold': 1.0},
     "elbow.collision_threshold: robot_description has no joint 'elbow' (its joints: "
     'shoulder, slide, wrist)'),
    ({'slide.collision_threshold': 'high'},
     "slide.collision_threshold: must be a number, got 'high'"),
    ({'slide.collision_threshold': float('inf')}, 'slide.collision_threshold: must be finite'),
])
def test_a_bad_threshold_rejects_the_urdf_with_its_name(make_node, threshold, message):
    node, probe = make_node(dict(PARAMETERS, **threshold))
    log = RosoutLines(probe, node)
    publish = description_publisher(probe)
    publish(arm())
    assert wait_for(lambda: dict(node.statistics.descriptions)['rejected'] == 1)
    assert node.model is None
    assert wait_for(lambda: log.containing(message)), log.lines
    level, line = log.containing(message)[0]
    assert line.startswith('robot_description rejected (still no model): ') and level == 40
