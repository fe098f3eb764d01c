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

The core (this package without :mod:`inverse_dynamics.node` and :mod:`inverse_dynamics.testing`)
needs numpy, numba and PyYAML and never imports ROS::

    from inverse_dynamics import load_model, inverse_dynamics
    model = load_model('config/seed_robot.yaml')
    tau = inverse_dynamics(model, q, qd, qdd)
"""

from inverse_dynamics.dynamics import (
    coriolis_matrix,
    gravity_vector,
    inverse_dynamics,
    inverse_dynamics_batch,
    mass_and_coriolis,
    mass_matrix,
    prepare,
    PreparedModel,
)
from inverse_dynamics.model import (
    ConfigError,
    Joint,
    model_from_parameters,
    model_to_parameters,
    model_warnings,
    RobotModel,
)
from inverse_dynamics.params_file import (
    load_model,
    load_parameters_file,
    model_from_node_parameters,
)

__all__ = [
    'ConfigError',
    'Joint',
    'PreparedModel',
    'RobotModel',
    'coriolis_matrix',
    'gravity_vector',
    'inverse_dynamics',
    'inverse_dynamics_batch',
    'load_model',
    'load_parameters_file',
    'mass_and_coriolis',
    'mass_matrix',
    'model_from_node_parameters',
    'model_from_parameters',
    'model_to_parameters',
    'model_warnings',
    'prepare',
]
