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
The physics plant: a robot model as MuJoCo's MJCF (mjcf.py) and as a simulated arm (arm.py).

Imports the mathematics and numpy, never ROS; mujoco only when a SimulatedArm is made, with a
one-line installation hint when it is missing (``pip install mujoco``).
"""

from inverse_dynamics.plant.arm import (
    Measurement, MUJOCO_HINT, SimulatedArm, UnstableSimulation)
from inverse_dynamics.plant.mjcf import (
    FRICTION_MODES, INTEGRATORS, padded_model, simulation_model, SimulationModel,
    urdf_for_mujoco)

__all__ = [
    'FRICTION_MODES',
    'INTEGRATORS',
    'MUJOCO_HINT',
    'Measurement',
    'SimulatedArm',
    'SimulationModel',
    'UnstableSimulation',
    'padded_model',
    'simulation_model',
    'urdf_for_mujoco',
]
