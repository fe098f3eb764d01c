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
Seeded identification cases: physically perturbed robots, and a script that fits two of them.

Run as a script (``python identification_cases.py``) it identifies the fixed cases of
:data:`CASES` and prints one JSON object: per case the identified parameters, the prior's
scales, the Newton steps, the warnings and the held-out RMS error over the noise. The tests
run it under several BLAS kernels and thread counts and compare what it prints.
"""

import importlib.metadata
import json
from pathlib import Path

from inverse_dynamics import (
    inverse_dynamics_batch, load_model, model_from_parameters, model_to_parameters)
from inverse_dynamics.offline.excitation import default_limits, excitation_trajectory
from inverse_dynamics.offline.identification import identify, regression_data, rms_errors
from inverse_dynamics.robot_files.urdf import model_from_urdf
import numpy as np

CONFIG = Path(__file__).resolve().parents[1] / 'config'
HELD_OUT = 0.2  # the share of the samples, at the end, that the fit does not see


def ur5():
    """Return the UR5 of example-robot-data, converted by this package's URDF reader."""
    path = importlib.metadata.distribution('example-robot-data').locate_file(
        'cmeel.prefix/share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf')
    return model_from_urdf(Path(path).read_bytes(), source='ur5_robot.urdf')


def perturbed(model, rng, spread=0.3):
    """
    Return ``model`` as a physical body, perturbed by up to +-spread, with drives added.

    The mass and each CoM coordinate are scaled by 1 +- spread, and so is each principal
    second moment about the CoM (the eigenvalues of Sigma_c = tr(I_c)/2 E - I_c, in the
    prior's principal axes, first raised to 1e-3 of the largest): a physical body whatever
    the draw (an Izz-only link becomes a thin one), so that a fit restricted to physical
    bodies can reach it. Armature 0.005-0.05 [kg m^2 | kg], viscous 0.05-0.5 and Coulomb
    0.05-0.5 friction [N m s/rad, N m | N s/m, N].

    :param model: the robot.
    :param rng: a numpy Generator.
    :param spread: the relative perturbation.
    :return: the perturbed robot.
    """
    tree = model_to_parameters(model)
    keys = {(0, 0): 'ixx', (0, 1): 'ixy', (0, 2): 'ixz', (1, 1): 'iyy', (1, 2): 'iyz',
            (2, 2): 'izz'}
    for name in model.joint_names:
        entry = tree[name]
        entry['mass'] *= rng.uniform(1 - spread, 1 + spread)
        entry['com'] = [value * rng.uniform(1 - spread, 1 + spread) for value in entry['com']]
        inertia = np.zeros((3, 3))
        for (row, column), key in keys.items():
            inertia[row, column] = inertia[column, row] = entry['inertia'][key]
        central = 0.5 * np.trace(inertia) * np.eye(3) - inertia
        values, vectors = np.linalg.eigh(central)
        values = np.maximum(values, 1e-3 * values.max()) * rng.uniform(
            1 - spread, 1 + spread, 3)
        central = vectors @ np.diag(values) @ vectors.T
        inertia = np.trace(central) * np.eye(3) - central
        entry['inertia'] = {key: float(inertia[place]) for place, key in keys.items()}
        entry['armature'] = float(rng.uniform(0.005, 0.05))
        entry['friction'] = {'viscous': float(rng.uniform(0.05, 0.5)),
                             'coulomb': float(rng.uniform(0.05, 0.5))}
    return model_from_parameters(tree, 'true robot')


def samples(true, excitation, rng, sigma, held_out=HELD_OUT):
    """
    Return (fitting, held_out) lists [q, qd, qdd, tau] of the efforts of ``true``.

    :param true: the robot that makes the efforts.
    :param excitation: its motion (:func:`excitation_trajectory`).
    :param rng: a numpy Generator, for the noise.
    :param sigma: the standard deviation of the Gaussian effort noise [N m | N], >= 0.
    :param held_out: the share of the samples, at the end, that the fit does not see.
    :return: (fitting, held_out).
    """
    states = (excitation.position, excitation.velocity, excitation.acceleration)
    tau = inverse_dynamics_batch(true, *states)
    tau = tau + rng.normal(scale=sigma, size=tau.shape) if sigma > 0 else tau
    split = int(round((1 - held_out) * len(tau)))
    values = (*states, tau)
    return [value[:split] for value in values], [value[split:] for value in values]


def ur5_case():
    """
    Return (prior, fitting, held_out, sigma) of the realistic UR5 case.

    The prior is the UR5; the true robot is perturbed (+-30 %, drives added); 40 s of Fourier
    excitation at 250 Hz; Gaussian effort noise of 0.05 N m.
    """
    prior = ur5()
    rng = np.random.default_rng(8)
    true = perturbed(prior, rng)
    excitation = excitation_trajectory(prior, 40.0, 250.0, default_limits(prior),
                                       evaluations=30)
    fitting, held_out = samples(true, excitation, rng, 0.05)
    return prior, fitting, held_out, 0.05


def inconsistent_case():
    """
    Return (prior, fitting, held_out, sigma) of the planar arm with inconsistent efforts.

    The planar 2R arm moves (q = [0.5 sin t, 0.3 cos 2t] rad, 50 Hz for 4 s) and the efforts
    are those of holding it still there: no parameters fit them, the noise estimate is that
    misfit, and the optimum presses links against the boundary of the physical set (the data
    of the identify_dynamics test of bad inputs, with exact rates).
    """
    prior = load_model(CONFIG / 'planar_2r.yaml')
    time = np.arange(200) / 50.0
    q = np.column_stack([0.5 * np.sin(time), 0.3 * np.cos(2 * time)])
    qd = np.column_stack([0.5 * np.cos(time), -0.6 * np.sin(2 * time)])
    qdd = np.column_stack([-0.5 * np.sin(time), -1.2 * np.cos(2 * time)])
    tau = inverse_dynamics_batch(prior, q, np.zeros_like(q), np.zeros_like(q))
    split = int(round((1 - HELD_OUT) * len(tau)))
    values = (q, qd, qdd, tau)
    return (prior, [value[:split] for value in values], [value[split:] for value in values],
            0.0)


CASES = {'ur5': ur5_case, 'planar inconsistent': inconsistent_case}


def main():
    """Identify every case of :data:`CASES` and print the results as one JSON object."""
    report = {}
    for name, build in CASES.items():
        prior, fitting, held_out, sigma = build()
        result = identify(prior, regression_data(prior, *fitting))
        held = rms_errors(result.model, *held_out)
        report[name] = {
            'parameters': result.parameters.tolist(), 'scales': result.scales.tolist(),
            'solver': result.solver, 'warnings': list(result.warnings),
            'held_out_over_noise': (held / sigma).tolist() if sigma > 0 else None,
        }
    print(json.dumps(report))


if __name__ == '__main__':
    main()
