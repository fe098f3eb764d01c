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
Fixtures of the node tests: a private rclpy context with a spinning executor, nodes and probes.

DDS discovery stays on this machine (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, set here for
this process and every subprocess it starts) on the domain ``ROS_DOMAIN_ID`` (``make test``
sets it; otherwise one in 11..19). Every test node lives in a namespace of its own (process id
and a counter), so parallel test runs on one domain never see each other's topics. The harness
is the package's own, :mod:`inverse_dynamics.testing`, which users test their systems with.
"""

import os

import pytest

# Before anything starts rclpy (the testing module and the node read them at context start).
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
if not os.environ.get('ROS_DOMAIN_ID'):
    os.environ['ROS_DOMAIN_ID'] = str(11 + os.getpid() % 9)


@pytest.fixture(scope='module')
def ros():
    """Yield a :class:`~inverse_dynamics.testing.RosContext` shared by one test module."""
    from inverse_dynamics.testing import RosContext

    context = RosContext(int(os.environ['ROS_DOMAIN_ID']))
    yield context
    context.close()


@pytest.fixture
def make_node(ros):
    """
    Yield a factory that starts an InverseDynamicsNode and its Probe in a fresh namespace.

    The factory takes the node's flat parameters (a dict), ``reliable_input`` (the probe's
    joint_states QoS) and keyword arguments for the node; it returns (node, probe).
    """
    from inverse_dynamics.testing import Probe, start_node

    created = []

    def factory(parameters=None, reliable_input=True, **kwargs):
        node = start_node(ros, parameters, **kwargs)
        probe = Probe(ros, node.get_namespace(), reliable_input)
        created.append((node, probe))
        return node, probe

    yield factory
    for node, probe in created:
        probe.destroy()
        ros.remove(node)


@pytest.fixture
def node_process(tmp_path):
    """Yield a factory that starts ``inverse_dynamics_node`` processes, killed at the end."""
    from node_support import NodeProcess

    started = []

    def start(*ros_arguments):
        started.append(NodeProcess(tmp_path, *ros_arguments))
        return started[-1]

    yield start
    for process in started:
        process.stop()
