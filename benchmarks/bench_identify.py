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
Identification benchmark: a 6-joint arm's parameters from 20 000 samples.

The arm is the UR5 of example-robot-data (its URDF converted by this package), with masses,
centres of mass and inertias perturbed by up to +-30 % and drives added as the "true" robot;
its URDF values are the prior. The samples follow an excitation trajectory of
:func:`inverse_dynamics.offline.excitation.excitation_trajectory` (200 s at 100 Hz), with Gaussian
effort noise. Timed: the compression of the samples, the base parameters and the physically
consistent fit (:func:`regression_data` + :func:`identify`), best of ``--rounds``; the first
call's compilation is not. Prints a table and ``IDENTIFY_JSON {...}`` as its last line.

Run: ``python benchmarks/bench_identify.py [--rounds N]``.
"""

import argparse
import importlib.metadata
import json
import time

from inverse_dynamics import inverse_dynamics_batch, model_from_parameters, model_to_parameters
from inverse_dynamics.offline.excitation import default_limits, excitation_trajectory
from inverse_dynamics.offline.identification import identify, regression_data, rms_errors
from inverse_dynamics.robot_files.urdf import model_from_urdf
import numpy as np

SAMPLES = 20_000
NOISE = 0.1  # [N m]


def ur5():
    """Return the UR5 of example-robot-data as a model."""
    path = importlib.metadata.distribution('example-robot-data').locate_file(
        'cmeel.prefix/share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf')
    return model_from_urdf(path.read_bytes(), source='ur5_robot.urdf')


def perturbed(model, rng):
    """Return the model with masses, CoMs and inertias scaled by 1 +- 0.3 and drives added."""
    tree = model_to_parameters(model)
    for name in model.joint_names:
        entry = tree[name]
        entry['mass'] *= rng.uniform(0.7, 1.3)
        entry['com'] = [value * rng.uniform(0.7, 1.3) for value in entry['com']]
        entry['inertia'] = {key: value * rng.uniform(0.7, 1.3)
                            for key, value in entry['inertia'].items()}
        entry['armature'] = float(rng.uniform(0.05, 0.5))
        entry['friction'] = {'viscous': float(rng.uniform(0.5, 3.0)),
                             'coulomb': float(rng.uniform(0.5, 3.0))}
    return model_from_parameters(tree, 'true robot')


def run(rounds=3):
    """
    Time the identification of the UR5 from 20 000 samples.

    :param rounds: timed repetitions (the best counts).
    :return: {'identify_seconds_20k', 'excitation_seconds', 'condition_number', 'rank',
        'rms_over_noise_identified', 'rms_over_noise_prior'} (RMS on 2000 held-out samples).
    """
    prior = ur5()
    rng = np.random.default_rng(7)
    true = perturbed(prior, rng)
    started = time.perf_counter()
    excitation = excitation_trajectory(prior, 220.0, 100.0, default_limits(prior))
    excitation_seconds = time.perf_counter() - started
    states = (excitation.position, excitation.velocity, excitation.acceleration)
    tau = inverse_dynamics_batch(true, *states)
    tau += rng.normal(scale=NOISE, size=tau.shape)
    fitting = [values[:SAMPLES] for values in (*states, tau)]
    held_out = [values[SAMPLES:] for values in (*states, tau)]
    identify(prior, regression_data(prior, *[values[:100] for values in fitting]))  # compile
    best, result = float('inf'), None
    for _ in range(rounds):
        started = time.perf_counter()
        result = identify(prior, regression_data(prior, *fitting))
        best = min(best, time.perf_counter() - started)
    return {
        'identify_seconds_20k': best,
        'excitation_seconds': excitation_seconds,
        'condition_number': result.base.condition_number,
        'rank': result.base.rank,
        'parameters': int(result.free.sum()),
        'rms_over_noise_identified': (rms_errors(result.model, *held_out) / NOISE).tolist(),
        'rms_over_noise_prior': (rms_errors(prior, *held_out) / NOISE).tolist(),
        'solver': result.solver,
    }


def format_table(report):
    """Return the benchmark's figures as text."""
    def vector(values):
        return '[' + ', '.join(f'{value:.3f}' for value in values) + ']'
    return '\n'.join([
        f'identification of the UR5 from {SAMPLES} samples: '
        f'{report["identify_seconds_20k"]:.2f} s ({report["solver"]})',
        f'excitation trajectory ({report["excitation_seconds"]:.1f} s to optimize): rank '
        f'{report["rank"]} of {report["parameters"]}, condition number '
        f'{report["condition_number"]:.4g}',
        f'held-out RMS / noise, identified: {vector(report["rms_over_noise_identified"])}',
        f'held-out RMS / noise, prior:      {vector(report["rms_over_noise_prior"])}',
    ])


def main(argv=None):
    """Run the benchmark and print the table and the IDENTIFY_JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--rounds', type=int, default=3)
    report = run(parser.parse_args(argv).rounds)
    print(format_table(report))
    print('IDENTIFY_JSON ' + json.dumps({'identify_seconds_20k': report['identify_seconds_20k']}))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
