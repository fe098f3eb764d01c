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
The sinusoid that the differentiation tests sample, and the error bounds of its estimates.

Trajectory: q_i(t) = c_i + A_i sin(w_i t + p_i) sampled every dt = 1 ms. A backward difference
of the exact velocity is the acceleration half a sample late, so its error is at most
dt / 2 max|d3q/dt3| + dt^2 / 6 max|d4q/dt4| per joint, and the effort error at most
max ||M(q)||_inf times that. Differentiating positions twice lags a full sample in
acceleration (error <= dt max|d3q/dt3| + dt^2 max|d4q/dt4|) and half a sample in velocity
(error <= dt / 2 max|d2q/dt2|), which enters through d(C qd)/d(qd) <= 2 ||C||_inf.
"""

import math

from inverse_dynamics import load_model, mass_and_coriolis
import numpy as np
from seed_case import SEED_FILE

MODEL = load_model(SEED_FILE)
DT_NS = 1_000_000
DT = DT_NS * 1e-9
CENTRE = np.array([0.8, 0.5, 0.15, 1.5, -0.5, 0.2])
AMPLITUDE = np.array([0.3, 0.25, 0.05, 0.4, 0.3, 0.5])
OMEGA = 2.0 * math.pi * np.array([0.5, 0.7, 0.4, 0.9, 1.1, 0.6])
PHASE = np.array([0.0, 0.5, 1.0, 1.5, 2.0, 2.5])
T0_NS = 50 * 10**9
# Error bounds of the estimates (see above), per joint.
QDD_ERROR_MEASURED_VELOCITY = DT / 2 * AMPLITUDE * OMEGA**3 + DT**2 / 6 * AMPLITUDE * OMEGA**4
QD_ERROR_DIFFERENTIATED = DT / 2 * AMPLITUDE * OMEGA**2 + DT**2 / 6 * AMPLITUDE * OMEGA**3
QDD_ERROR_DIFFERENTIATED = DT * AMPLITUDE * OMEGA**3 + DT**2 * AMPLITUDE * OMEGA**4


def trajectory(t):
    """Return q, qd, qdd of the test trajectory at time t [s]."""
    angle = OMEGA * t + PHASE
    return (CENTRE + AMPLITUDE * np.sin(angle), AMPLITUDE * OMEGA * np.cos(angle),
            -AMPLITUDE * OMEGA**2 * np.sin(angle))


def stamps(count):
    """Return ``count`` stamps [ns], dt apart from T0_NS."""
    return [T0_NS + k * DT_NS for k in range(count)]


def effort_bound(q, qd, qdd_error, qd_error=None):
    """Return per joint the largest effort error that the given per-joint errors can cause."""
    mass, coriolis = mass_and_coriolis(MODEL, q, qd)
    bound = np.abs(mass) @ qdd_error
    if qd_error is not None:
        bound += 2 * np.abs(coriolis) @ qd_error
    return 1.01 * bound + 1e-9
