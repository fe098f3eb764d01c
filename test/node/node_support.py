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

"""Messages and checks shared by the node tests: JointStates of the seed robot, answers."""

from inverse_dynamics import load_model, load_parameters_file
import numpy as np
from seed_case import Q, QD, SEED_FILE

SEED = load_parameters_file(SEED_FILE)
SEED_MODEL = load_model(SEED_FILE)
JOINTS = SEED_MODEL.joint_names
# Input order: shuffled, with joints that are not in the model.
SHUFFLED = ('gripper_finger', 'joint4', 'joint1', 'joint6', 'camera_pan', 'joint3', 'joint5',
            'joint2')


def joint_state(q=Q, qd=QD, stamp_ns=1_000_000_000, order=SHUFFLED, extra=(0.25, -1.5),
                frame_id='base', joints=JOINTS):
    """Return a JointState of model-order ``q``, ``qd`` sent in ``order`` (None: no velocity)."""
    from sensor_msgs.msg import JointState

    message = JointState()
    message.header.stamp.sec, message.header.stamp.nanosec = divmod(int(stamp_ns), 10**9)
    message.header.frame_id = frame_id
    extras = iter(extra * len(order))
    values = {name: (float(q[i]), None if qd is None else float(qd[i]))
              for i, name in enumerate(joints)}
    message.name = list(order)
    message.position = [values[name][0] if name in values else next(extras) for name in order]
    if qd is not None:
        message.velocity = [values[name][1] if name in values else 0.5 for name in order]
    return message


def seed_parameters(**changes):
    """Return the seed robot's flat parameters with ``changes`` applied."""
    parameters = dict(SEED)
    parameters.update(changes)
    return parameters


def assert_answer(answer, expected, q=Q, qd=QD, stamp_ns=None, tolerance=1e-9):
    """Check a (joint_torques, effort_commands) answer: efforts, state used, names, stamp."""
    torques, commands = answer
    assert tuple(torques.name) == JOINTS
    np.testing.assert_allclose(torques.effort, expected, rtol=0, atol=tolerance)
    np.testing.assert_allclose(commands.data, expected, rtol=0, atol=tolerance)
    np.testing.assert_allclose(torques.position, q, rtol=0, atol=0)
    np.testing.assert_allclose(torques.velocity, qd, rtol=0, atol=0)
    if stamp_ns is not None:
        stamp = torques.header.stamp
        assert stamp.sec * 10**9 + stamp.nanosec == stamp_ns
