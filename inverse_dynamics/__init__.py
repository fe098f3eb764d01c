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
Inverse dynamics of serial arms: tau = M(q) qdd + C(q, qd) qd + g(q).

The public Python API: every name below, whatever subpackage it lives in (the subpackages'
module paths are internal and may change). The core needs numpy, numba and PyYAML and never
imports ROS; the test harness' names (``RosContext``, ``Probe``, ``running_node``, ...) come
from :mod:`inverse_dynamics.testing`, which needs rclpy, and are imported when first used::

    from inverse_dynamics import load_model, inverse_dynamics
    model = load_model('config/seed_robot.yaml')
    tau = inverse_dynamics(model, q, qd, qdd)

The subpackages: ``mathematics`` (model, dynamics, kinematics, regressor, closed form,
the external-torque observer),
``robot_files`` (parameter YAML, URDF), ``node`` (the ROS 2 node), ``offline`` (recordings,
profiles, identification), ``tools`` (the console tools), ``plant`` (the MuJoCo plant).
"""

import importlib

from inverse_dynamics.mathematics.dynamics import (
    coriolis_matrix,
    frame_jacobian,
    friction_vector,
    gravity_vector,
    inverse_dynamics,
    inverse_dynamics_batch,
    mass_and_coriolis,
    mass_matrix,
    prepare,
    PreparedModel,
    tip_jacobian,
    wrench_efforts,
)
from inverse_dynamics.mathematics.model import (
    ConfigError,
    Frame,
    Joint,
    make_joint,
    make_model,
    make_payload,
    model_from_parameters,
    model_to_parameters,
    model_warnings,
    Payload,
    RobotModel,
    with_payload,
)
from inverse_dynamics.robot_files.params_file import (
    load_model,
    load_parameters_file,
    model_from_node_parameters,
)

# Imported when first used: the URDF reader, the regressor, the offline work and the harness
# cost import time that the node and most tools do not need (and the harness needs rclpy).
_LAZY = {
    'convert_urdf': 'inverse_dynamics.robot_files.urdf',
    'model_from_urdf': 'inverse_dynamics.robot_files.urdf',
    'parameters_from_urdf': 'inverse_dynamics.robot_files.urdf',
    'forward_kinematics': 'inverse_dynamics.mathematics.kinematics',
    'CollisionDetector': 'inverse_dynamics.mathematics.observer',
    'external_wrench': 'inverse_dynamics.mathematics.observer',
    'MomentumObserver': 'inverse_dynamics.mathematics.observer',
    'model_from_parameter_vector': 'inverse_dynamics.mathematics.regressor',
    'model_to_parameter_vector': 'inverse_dynamics.mathematics.regressor',
    'parameter_names': 'inverse_dynamics.mathematics.regressor',
    'torque_regressor': 'inverse_dynamics.mathematics.regressor',
    'torque_regressor_batch': 'inverse_dynamics.mathematics.regressor',
    'complete': 'inverse_dynamics.offline.recording',
    'read_recording': 'inverse_dynamics.offline.recording',
    'Recording': 'inverse_dynamics.offline.recording',
    'write_csv': 'inverse_dynamics.offline.csv_files',
    'write_joint_state_bag': 'inverse_dynamics.offline.bags',
    'excitation_trajectory': 'inverse_dynamics.offline.excitation',
    'identify': 'inverse_dynamics.offline.identification',
    'regression_data': 'inverse_dynamics.offline.identification',
    'SimulatedArm': 'inverse_dynamics.plant.arm',
    'simulation_model': 'inverse_dynamics.plant.mjcf',
    'closed_loop': 'inverse_dynamics.testing',
    'EffortController': 'inverse_dynamics.testing',
    'JointStateRecorder': 'inverse_dynamics.testing',
    'Probe': 'inverse_dynamics.testing',
    'RosProcess': 'inverse_dynamics.testing',
    'RosContext': 'inverse_dynamics.testing',
    'running_node': 'inverse_dynamics.testing',
    'start_node': 'inverse_dynamics.testing',
    'unique_namespace': 'inverse_dynamics.testing',
    'wait_for': 'inverse_dynamics.testing',
}


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    'closed_loop',
    'CollisionDetector',
    'complete',
    'ConfigError',
    'convert_urdf',
    'coriolis_matrix',
    'EffortController',
    'excitation_trajectory',
    'external_wrench',
    'forward_kinematics',
    'Frame',
    'frame_jacobian',
    'friction_vector',
    'gravity_vector',
    'identify',
    'inverse_dynamics',
    'inverse_dynamics_batch',
    'Joint',
    'JointStateRecorder',
    'load_model',
    'load_parameters_file',
    'make_joint',
    'make_model',
    'make_payload',
    'mass_and_coriolis',
    'mass_matrix',
    'model_from_node_parameters',
    'model_from_parameter_vector',
    'model_from_parameters',
    'model_from_urdf',
    'model_to_parameter_vector',
    'model_to_parameters',
    'model_warnings',
    'MomentumObserver',
    'parameter_names',
    'parameters_from_urdf',
    'Payload',
    'prepare',
    'PreparedModel',
    'Probe',
    'read_recording',
    'Recording',
    'regression_data',
    'RobotModel',
    'RosContext',
    'RosProcess',
    'running_node',
    'SimulatedArm',
    'simulation_model',
    'start_node',
    'tip_jacobian',
    'torque_regressor',
    'torque_regressor_batch',
    'unique_namespace',
    'wait_for',
    'with_payload',
    'write_csv',
    'write_joint_state_bag',
    'wrench_efforts',
]
