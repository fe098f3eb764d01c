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
The node's commands beyond joint states over DDS: absurd wrenches refused, bursts throttled.

The node's log is read where ROS puts it, on /rosout; the counts on /diagnostics as the probe
receives them.
"""

import time

from inverse_dynamics import inverse_dynamics
from inverse_dynamics.testing import wait_for
from node_support import assert_answer, joint_state, RosoutLines, SEED_MODEL, seed_parameters
import numpy as np
import pytest
from seed_case import Q, QD

pytestmark = pytest.mark.dds
PLAIN = inverse_dynamics(SEED_MODEL, Q, QD, np.zeros(6))
BURST = 1000


def wrench_stamped(wrench, frame=''):
    from geometry_msgs.msg import WrenchStamped

    message = WrenchStamped()
    message.header.frame_id = frame
    force, torque = message.wrench.force, message.wrench.torque
    force.x, force.y, force.z, torque.x, torque.y, torque.z = map(float, wrench)
    return message


def _diagnostics(probe, key):
    with probe.lock:
        messages = list(probe.diagnostics)
    return [{item.key: item.value for item in message.status[0].values}.get(key)
            for message in messages]


def test_an_absurd_wrench_is_refused_and_joint_states_go_on_without_a_warning(make_node,
                                                                              recwarn):
    from rcl_interfaces.msg import Log

    node, probe = make_node(seed_parameters(acceleration_source='zero', diagnostics_period=0.05))
    log = RosoutLines(probe, node)
    assert_answer(probe.connect(joint_state()), PLAIN)
    probe.wrench_publisher.publish(wrench_stamped([1e308, 0.0, 0.0, 0.0, 0.0, 1e308]))
    assert wait_for(lambda: node.statistics.wrenches['rejected'] == 1)
    for _ in range(5):
        assert_answer(probe.exchange(joint_state()), PLAIN)
    assert sum(node.statistics.drops.values()) == 0
    assert wait_for(lambda: log.containing('tip_wrench rejected'))
    [(level, line)] = log.containing('tip_wrench rejected')
    assert level == Log.ERROR
    assert line.startswith('tip_wrench rejected (keeping the previous one): wrench.force.x: '
                           'must be at most 1e9 in magnitude (SI units; larger values overflow '
                           'the dynamics), got 1e+308')
    # Diagnostics published meanwhile (every 50 ms) counted it and said no wrench is in force.
    assert wait_for(lambda: '1' in _diagnostics(probe, 'tip_wrench.rejected'))
    assert _diagnostics(probe, 'tip_wrench')[-1] == 'none'
    assert [str(warning.message) for warning in recwarn
            if issubclass(warning.category, RuntimeWarning)] == []


def test_a_thousand_bad_payloads_and_wrenches_give_one_line(make_node):
    from geometry_msgs.msg import InertiaStamped
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    node, probe = make_node(seed_parameters(acceleration_source='zero', diagnostics_period=0.1))
    # The throttle lets one line through per 5 s; longer than any run of this test, so that
    # the count does not depend on how fast the machine is.
    node.statistics._commands.period = 3600.0
    log = RosoutLines(probe, node)
    probe.connect(joint_state())
    payloads = probe.node.create_publisher(InertiaStamped, 'payload', QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    assert wait_for(lambda: payloads.get_subscription_count() > 0)
    bad_payload = InertiaStamped()
    bad_payload.inertia.m = -1.0
    statistics = node.statistics
    for sent in range(1, BURST + 1):
        # One at a time: the subscriptions keep the latest message only.
        probe.wrench_publisher.publish(wrench_stamped([1e308] + [0.0] * 5))
        payloads.publish(bad_payload)
        assert wait_for(lambda: statistics.wrenches['rejected'] == sent
                        and statistics.payloads['rejected'] == sent)
    assert statistics.wrenches['accepted'] == 0 and statistics.payloads['accepted'] == 0
    time.sleep(0.5)  # for /rosout to deliver what was logged
    lines = log.containing('rejected (keeping the previous one)')
    assert len(lines) == 1, lines
    assert lines[0][1].startswith('tip_wrench rejected (keeping the previous one): '
                                  'wrench.force.x: must be at most 1e9')
    # The counts are on /diagnostics.
    assert wait_for(lambda: str(BURST) in _diagnostics(probe, 'tip_wrench.rejected'))
    assert wait_for(lambda: str(BURST) in _diagnostics(probe, 'payload_topic.rejected'))
    assert_answer(probe.exchange(joint_state()), PLAIN)
