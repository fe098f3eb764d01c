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
The seed document's reference case (seed_case.yaml beside this file), as numpy arrays.

Q, QD, QDD: the state [rad, m, rad/s, m/s, rad/s^2, m/s^2]; PRINTED_*: the document's 4-decimal
printout of M, C, g and tau; the other names are the unrounded and derived references. The
robot is config/seed_robot.yaml (CONFIG below).
"""

from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config'
SEED_FILE = CONFIG / 'seed_robot.yaml'
RIGID_FILE = CONFIG / 'seed_robot_rigid.yaml'
_CASE = yaml.safe_load((Path(__file__).with_name('seed_case.yaml')).read_text())

Q = np.array(_CASE['position'])
QD = np.array(_CASE['velocity'])
QDD = np.array(_CASE['acceleration'])
PRINTED_M = np.array(_CASE['printed']['M'])
PRINTED_C = np.array(_CASE['printed']['C'])
PRINTED_G = np.array(_CASE['printed']['g'])
PRINTED_TAU = np.array(_CASE['printed']['tau'])
M11 = _CASE['unrounded']['M11']
M12 = _CASE['unrounded']['M12']
G12 = np.array(_CASE['unrounded']['g12'])
TAU = np.array(_CASE['unrounded']['tau'])
C_QD_PLUS_G = np.array(_CASE['unrounded']['coriolis_plus_gravity'])
G_VERTICAL = np.array(_CASE['unrounded']['g_vertical'])
RIGID_M = np.array(_CASE['rigid']['M'])
RIGID_G = np.array(_CASE['rigid']['g'])
RIGID_TAU = np.array(_CASE['rigid']['tau'])
RIGID_TAU12_MOVING_WRIST = np.array(_CASE['rigid']['tau12_moving_wrist'])
