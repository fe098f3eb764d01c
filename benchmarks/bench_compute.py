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
Compute benchmark: the package's dynamics side by side with Pinocchio, in one process.

Both libraries get the same robots, built from the same numbers: the seed robot (rigid
variant, ``config/seed_robot_rigid.yaml``) and a 7-joint Panda-like arm with dense inertia
tensors and non-parallel, slightly tilted joint axes. Before any timing, both sides must agree
to 1e-9 on tau, M, C and g over seeded random states; then each operation is timed in
interleaved rounds (ours, Pinocchio, ours, ...) so machine noise hits both alike, and the
medians are compared. Times are per call [us]; ratios are ours / Pinocchio (lower is better).
The external-torque observer's step (``MomentumObserver.update``, one sample) is checked
against the same recursion written with Pinocchio's M, C and g, and timed against our own tau
(its ratio is observer / tau).

Run: ``python benchmarks/bench_compute.py [--rounds N]``.
"""

import argparse
import json
import math
import os
import statistics
import sys
import timeit

from inverse_dynamics.mathematics.dynamics import (
    coriolis_matrix, gravity_vector, inverse_dynamics, inverse_dynamics_batch, mass_and_coriolis,
    mass_matrix)
from inverse_dynamics.mathematics.model import DEFAULT_GRAVITY, INERTIA_KEYS, model_from_parameters
from inverse_dynamics.mathematics.observer import MomentumObserver
from inverse_dynamics.robot_files.params_file import load_parameters_file
import numpy as np
import pinocchio as pin

CONFIG_DIRECTORY = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                'config')
AGREEMENT_TOLERANCE = 1e-9
BATCH_SAMPLES = 100_000
OBSERVER_GAIN = 50.0  # [1/s], the node's default
OBSERVER_STEP = 1e-3  # [s] between the observer's samples, as at 1 kHz

# A Panda-like arm: the joint origins of the Franka Emika Panda description (xyz [m], rpy
# [rad]), masses [kg] and CoMs [m] of its order of magnitude, and dense inertia tensors
# R diag(moments) R^T [kg m^2] with principal axes turned by ``principal_rpy`` [rad]. Each joint
# axis is z tilted by ``tilt`` (normalised below), so no two axes are parallel and no axis is a
# coordinate axis.
_HALF_PI = math.pi / 2
_PANDA_LIKE = (
    # origin_xyz, origin_rpy, tilt, mass, com, moments, principal_rpy
    ((0.0, 0.0, 0.333), (0.0, 0.0, 0.0), (0.02, -0.01),
     4.97, (0.0039, 0.0021, -0.0476), (0.70, 0.71, 0.0091), (0.1, 0.2, 0.3)),
    ((0.0, 0.0, 0.0), (-_HALF_PI, 0.0, 0.0), (-0.03, 0.02),
     0.65, (-0.0031, -0.0287, 0.0035), (0.0080, 0.0281, 0.0260), (0.4, -0.2, 0.1)),
    ((0.0, -0.316, 0.0), (_HALF_PI, 0.0, 0.0), (0.01, 0.04),
     3.23, (0.0275, 0.0393, -0.0665), (0.0372, 0.0362, 0.0108), (-0.3, 0.1, 0.5)),
    ((0.0825, 0.0, 0.0), (_HALF_PI, 0.0, 0.0), (-0.02, -0.03),
     3.59, (-0.0532, 0.1044, 0.0275), (0.0259, 0.0196, 0.0283), (0.2, 0.3, -0.4)),
    ((-0.0825, 0.384, 0.0), (-_HALF_PI, 0.0, 0.0), (0.03, 0.01),
     1.23, (-0.0120, 0.0411, -0.0384), (0.0355, 0.0295, 0.0086), (-0.1, -0.4, 0.2)),
    ((0.0, 0.0, 0.0), (_HALF_PI, 0.0, 0.0), (-0.01, 0.02),
     1.67, (0.0601, -0.0141, -0.0105), (0.0020, 0.0044, 0.0054), (0.5, 0.1, -0.2)),
    ((0.088, 0.0, 0.0), (_HALF_PI, 0.0, 0.0), (0.02, 0.03),
     0.74, (0.0105, -0.0043, 0.0616), (0.0125, 0.0100, 0.0048), (0.3, -0.1, 0.4)),
)


def _rpy_matrix(rpy):
    """Return Rz(yaw) Ry(pitch) Rx(roll), computed by Pinocchio (not by the code under test)."""
    return pin.rpy.rpyToMatrix(*(float(angle) for angle in rpy))


def panda_like_parameters():
    """
    Return the flat ROS parameters of the 7-joint Panda-like arm.

    :return: dotted parameter names to values, as :func:`model_from_parameters` takes them.
    """
    parameters = {'joints': [f'panda_joint{i + 1}' for i in range(len(_PANDA_LIKE))],
                  'gravity': [0.0, 0.0, -9.81]}
    for name, (xyz, rpy, tilt, mass, com, moments, principal_rpy) in zip(
            parameters['joints'], _PANDA_LIKE):
        axis = np.array([tilt[0], tilt[1], 1.0])
        rotation = _rpy_matrix(principal_rpy)
        inertia = rotation @ np.diag(moments) @ rotation.T
        parameters.update({
            f'{name}.type': 'revolute',
            f'{name}.axis': (axis / np.linalg.norm(axis)).tolist(),
            f'{name}.origin_xyz': list(xyz),
            f'{name}.origin_rpy': list(rpy),
            f'{name}.mass': mass,
            f'{name}.com': list(com),
        })
        for key, (row, col) in zip(INERTIA_KEYS, ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2),
                                                  (2, 2))):
            parameters[f'{name}.inertia.{key}'] = float(inertia[row, col])
    return parameters


def actuated_parameters(parameters):
    """
    Return ``parameters`` with a drive on every joint and a payload on the last link.

    Armature 0.05-0.2 kg m^2, viscous 0.5, Coulomb 1.5 N m per joint, and a 1.5 kg payload
    with a dense inertia 0.1 m off the last joint's axis: every term of the actuated model
    is exercised.

    :param parameters: flat parameters of a rigid arm.
    :return: new flat parameters.
    """
    actuated = dict(parameters)
    for index, name in enumerate(parameters['joints']):
        actuated[f'{name}.armature'] = 0.05 + 0.15 * index / max(1, len(parameters['joints']))
        actuated[f'{name}.friction.viscous'] = 0.5
        actuated[f'{name}.friction.coulomb'] = 1.5
    actuated.update({'payload.mass': 1.5, 'payload.com': [0.1, 0.02, 0.05],
                     'payload.inertia.ixx': 0.004, 'payload.inertia.iyy': 0.005,
                     'payload.inertia.izz': 0.003, 'payload.inertia.ixy': 0.0005})
    return actuated


def friction_closed_form(parameters, qd):
    """Return viscous qd + coulomb tanh(qd / s) of flat parameters (s default 0.01)."""
    names = parameters['joints']
    viscous = np.array([parameters.get(f'{name}.friction.viscous', 0.0) for name in names])
    coulomb = np.array([parameters.get(f'{name}.friction.coulomb', 0.0) for name in names])
    smoothing = np.array([parameters.get(f'{name}.friction.smoothing_velocity', 0.01)
                          for name in names])
    return viscous * qd + coulomb * np.tanh(qd / smoothing)


def pinocchio_model(parameters):
    """
    Build a Pinocchio model, joint by joint, from the same flat parameters.

    Reads the numbers directly (defaults as documented for the parameter file: zero origin,
    zero inertia entries, gravity (0, 0, -9.81)), without going through the loader under test.
    Armature goes into ``model.armature``, the payload onto the last joint's body with
    ``appendBodyToJoint``; Pinocchio has no friction in its dynamics.

    :param parameters: flat parameters (``joints``, ``<joint>.type``, ...).
    :return: a ``pin.Model``.
    """
    model = pin.Model()
    model.gravity.linear = np.array(parameters.get('gravity', DEFAULT_GRAVITY), dtype=float)
    parent = 0
    for name in parameters['joints']:
        axis = np.array(parameters[f'{name}.axis'], dtype=float)
        axis /= np.linalg.norm(axis)
        if parameters[f'{name}.type'] == 'prismatic':
            joint = pin.JointModelPrismaticUnaligned(axis)
        else:
            joint = pin.JointModelRevoluteUnaligned(axis)
        placement = pin.SE3(_rpy_matrix(parameters.get(f'{name}.origin_rpy', (0.0, 0.0, 0.0))),
                            np.array(parameters.get(f'{name}.origin_xyz', (0.0, 0.0, 0.0)),
                                     dtype=float))
        parent = model.addJoint(parent, joint, placement, name)
        ixx, ixy, ixz, iyy, iyz, izz = (float(parameters.get(f'{name}.inertia.{key}', 0.0))
                                        for key in INERTIA_KEYS)
        inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        model.appendBodyToJoint(
            parent,
            pin.Inertia(float(parameters[f'{name}.mass']),
                        np.array(parameters.get(f'{name}.com', (0.0, 0.0, 0.0)), dtype=float),
                        inertia),
            pin.SE3.Identity())
    if parameters.get('payload.mass', 0.0):
        ixx, ixy, ixz, iyy, iyz, izz = (float(parameters.get(f'payload.inertia.{key}', 0.0))
                                        for key in INERTIA_KEYS)
        model.appendBodyToJoint(parent, pin.Inertia(
            float(parameters['payload.mass']), np.array(parameters['payload.com'], dtype=float),
            np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])), pin.SE3.Identity())
    model.armature = np.array([float(parameters.get(f'{name}.armature', 0.0))
                               for name in parameters['joints']])
    return model


def robots():
    """
    Return the benchmark robots as (label, flat parameters) pairs.

    :return: a list of two pairs: the rigid seed robot and the Panda-like arm.
    """
    seed = load_parameters_file(os.path.join(CONFIG_DIRECTORY, 'seed_robot_rigid.yaml'))
    return [('seed_rigid_6dof', seed), ('panda_like_7dof', panda_like_parameters())]


def _states(dof, count, seed):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-math.pi, math.pi, (count, dof)), rng.uniform(-2.0, 2.0, (count, dof)),
            rng.uniform(-5.0, 5.0, (count, dof)))


def check_agreement(ours, theirs, parameters, count=200, seed=5):
    """
    Assert that both libraries compute the same tau, M, C and g on seeded random states.

    :param ours: our RobotModel.
    :param theirs: the Pinocchio model of the same robot.
    :param parameters: its flat parameters (for the friction, which Pinocchio lacks).
    :param count: number of random states.
    :param seed: random seed.
    :return: the largest absolute difference seen, over all quantities.
    :raises AssertionError: if any difference exceeds ``AGREEMENT_TOLERANCE``.
    """
    data = theirs.createData()
    worst = {'tau': 0.0, 'M': 0.0, 'C': 0.0, 'g': 0.0, 'batch': 0.0}
    positions, velocities, accelerations = _states(ours.dof, count, seed)
    for q, qd, qdd in zip(positions, velocities, accelerations):
        mass, coriolis = mass_and_coriolis(ours, q, qd)
        pairs = {
            'tau': (inverse_dynamics(ours, q, qd, qdd),
                    pin.rnea(theirs, data, q, qd, qdd) + friction_closed_form(parameters, qd)),
            'M': (mass, pin.crba(theirs, data, q)),
            'C': (coriolis, pin.computeCoriolisMatrix(theirs, data, q, qd)),
            'g': (gravity_vector(ours, q), pin.computeGeneralizedGravity(theirs, data, q)),
        }
        for key, (mine, reference) in pairs.items():
            worst[key] = max(worst[key], float(np.abs(mine - reference).max()))
        worst['M'] = max(worst['M'], float(np.abs(mass_matrix(ours, q) - mass).max()))
        worst['C'] = max(worst['C'], float(np.abs(coriolis_matrix(ours, q, qd) - coriolis).max()))
    batch = inverse_dynamics_batch(ours, positions, velocities, accelerations)
    reference = np.array([pin.rnea(theirs, data, q, qd, qdd)
                          + friction_closed_form(parameters, qd)
                          for q, qd, qdd in zip(positions, velocities, accelerations)])
    worst['batch'] = float(np.abs(batch - reference).max())
    for key, error in worst.items():
        assert error < AGREEMENT_TOLERANCE, (
            f'{ours.source}: {key} differs from Pinocchio by {error:.3e} '
            f'(tolerance {AGREEMENT_TOLERANCE:g}); refusing to time wrong numbers')
    return max(worst.values())


def check_observer(ours, theirs, parameters, count=100, seed=7):
    """
    Assert that the observer equals its recursion with Pinocchio's M, C and g along samples.

    :param ours: our RobotModel.
    :param theirs: the Pinocchio model of the same robot (with its armature).
    :param parameters: its flat parameters (for the friction).
    :param count: samples, 1 ms apart, of random states and efforts.
    :param seed: random seed.
    :return: the largest absolute difference of r.
    :raises AssertionError: if it exceeds ``AGREEMENT_TOLERANCE``.
    """
    data = theirs.createData()
    observer = MomentumObserver(ours, OBSERVER_GAIN)
    alpha = -np.expm1(-OBSERVER_GAIN * OBSERVER_STEP)
    positions, velocities, efforts = _states(ours.dof, count, seed)
    worst = 0.0
    last = None
    for k, (q, qd, effort) in enumerate(zip(positions, velocities, efforts)):
        mass = pin.crba(theirs, data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T
        beta = (effort - friction_closed_form(parameters, qd)
                + pin.computeCoriolisMatrix(theirs, data, q, qd).T @ qd
                - pin.computeGeneralizedGravity(theirs, data, q))
        momentum = mass @ qd
        if last is None:
            expected = np.zeros(ours.dof)
        else:
            measured = (momentum - last[0]) / OBSERVER_STEP - (beta + last[1]) / 2
            expected = last[2] + alpha * (measured - last[2])
        last = (momentum, beta, expected)
        r = observer.update(k * OBSERVER_STEP, q, qd, effort)
        worst = max(worst, float(np.abs(r - expected).max() / max(1.0, np.abs(expected).max())))
    assert worst < AGREEMENT_TOLERANCE, (
        f'{ours.source}: the observer differs from its Pinocchio recursion by {worst:.3e} '
        '(relative); refusing to time wrong numbers')
    return worst


class ObserverSteps:
    """One call: the observer takes the next sample (1 ms on) of a fixed state and effort."""

    def __init__(self, model, q, qd, effort):
        """Start an observer of ``model`` at a state (q, qd) with the efforts ``effort``."""
        self.observer = MomentumObserver(model, OBSERVER_GAIN)
        self.q, self.qd, self.effort = q, qd, effort
        self.t = 0.0
        self()

    def __call__(self):
        """Take one sample; return r."""
        self.t += OBSERVER_STEP
        return self.observer.update(self.t, self.q, self.qd, self.effort)


def _timer(function, arguments):
    return timeit.Timer('function(*arguments)',
                        globals={'function': function, 'arguments': arguments})


def time_pair(mine, theirs, rounds, target_seconds=0.01):
    """
    Time two calls in interleaved rounds and return the median seconds per call of each.

    :param mine: (function, arguments) of our side.
    :param theirs: (function, arguments) of Pinocchio's side.
    :param rounds: number of rounds per side.
    :param target_seconds: duration of one round [s]; sets the calls per round.
    :return: (our median [s], Pinocchio median [s]).
    """
    timers = [_timer(*mine), _timer(*theirs)]
    numbers = []
    for timer in timers:
        number, _ = timer.autorange()
        elapsed = timer.timeit(number)
        numbers.append(max(1, int(number * target_seconds / elapsed)))
    samples = ([], [])
    for _ in range(rounds):
        for timer, number, sample in zip(timers, numbers, samples):
            sample.append(timer.timeit(number) / number)
    return statistics.median(samples[0]), statistics.median(samples[1])


def _mcg_ours(model, q, qd):
    mass_and_coriolis(model, q, qd)
    gravity_vector(model, q)


def _mcg_pinocchio(model, data, q, qd):
    pin.crba(model, data, q)
    pin.computeCoriolisMatrix(model, data, q, qd)
    pin.computeGeneralizedGravity(model, data, q)


def _pinocchio_loop(model, data, positions, velocities, accelerations):
    rnea = pin.rnea
    for k in range(positions.shape[0]):
        rnea(model, data, positions[k], velocities[k], accelerations[k])


def bench_robot(label, parameters, rounds):
    """
    Check and time one robot.

    :param label: the robot's name in the report.
    :param parameters: its flat parameters.
    :param rounds: timing rounds per operation and side.
    :return: a dictionary of per-call medians [us], ratios and the agreement error.
    """
    ours = model_from_parameters(parameters, source=label)
    theirs = pinocchio_model(parameters)
    data = theirs.createData()
    assert theirs.nv == ours.dof
    agreement = check_agreement(ours, theirs, parameters)
    driven = actuated_parameters(parameters)
    ours_driven = model_from_parameters(driven, source=f'{label} with drives and payload')
    theirs_driven = pinocchio_model(driven)
    data_driven = theirs_driven.createData()
    agreement = max(agreement, check_agreement(ours_driven, theirs_driven, driven))
    observer_agreement = max(check_observer(ours, theirs, parameters),
                             check_observer(ours_driven, theirs_driven, driven))
    positions, velocities, accelerations = _states(ours.dof, 1, seed=11)
    q, qd, qdd = positions[0], velocities[0], accelerations[0]
    operations = {
        'tau': ((inverse_dynamics, (ours, q, qd, qdd)), (pin.rnea, (theirs, data, q, qd, qdd))),
        'mcg': ((_mcg_ours, (ours, q, qd)), (_mcg_pinocchio, (theirs, data, q, qd))),
        'mass': ((mass_matrix, (ours, q)), (pin.crba, (theirs, data, q))),
        'coriolis': ((coriolis_matrix, (ours, q, qd)),
                     (pin.computeCoriolisMatrix, (theirs, data, q, qd))),
        'gravity': ((gravity_vector, (ours, q)),
                    (pin.computeGeneralizedGravity, (theirs, data, q))),
        # With armature, friction and a payload: against the rigid tau of the same robot, and
        # against Pinocchio with its armature and payload (its rnea has no friction to pay).
        'tau_actuated': ((inverse_dynamics, (ours_driven, q, qd, qdd)),
                         (pin.rnea, (theirs_driven, data_driven, q, qd, qdd))),
        'tau_actuated_vs_plain': ((inverse_dynamics, (ours_driven, q, qd, qdd)),
                                  (inverse_dynamics, (ours, q, qd, qdd))),
        # One sample of the external-torque observer against one tau, both ours, same robot.
        'observer_vs_tau': ((ObserverSteps(ours, q, qd, qdd), ()),
                            (inverse_dynamics, (ours, q, qd, qdd))),
    }
    result = {'dof': ours.dof, 'max_abs_error_vs_pinocchio': agreement,
              'observer_relative_error_vs_pinocchio': observer_agreement}
    for name, (mine, reference) in operations.items():
        mine_seconds, reference_seconds = time_pair(mine, reference, rounds)
        result[f'{name}_us'] = mine_seconds * 1e6
        result[f'{name}_pinocchio_us'] = reference_seconds * 1e6
        result[f'{name}_ratio'] = mine_seconds / reference_seconds
    batch = _states(ours.dof, BATCH_SAMPLES, seed=13)
    mine_seconds, reference_seconds = time_pair(
        (inverse_dynamics_batch, (ours,) + batch),
        (_pinocchio_loop, (theirs, data) + batch), rounds=max(3, rounds // 5),
        target_seconds=0.0)
    result['batch_us_per_sample'] = mine_seconds / BATCH_SAMPLES * 1e6
    result['batch_pinocchio_loop_us_per_sample'] = reference_seconds / BATCH_SAMPLES * 1e6
    result['batch_ratio'] = mine_seconds / reference_seconds
    return result


def run(rounds=25):
    """
    Run the compute benchmark on every robot.

    :param rounds: timing rounds per operation and side.
    :return: {'robots': {label: result}, 'summary': {key: value}} with the worst-robot ratios.
    """
    # The first call compiles (or loads from the on-disk cache) every numba kernel.
    warm_model = model_from_parameters(panda_like_parameters())
    zero = np.zeros(warm_model.dof)
    inverse_dynamics(warm_model, zero, zero, zero)
    inverse_dynamics_batch(warm_model, zero[None], zero[None], zero[None])
    mass_and_coriolis(warm_model, zero, zero)
    mass_matrix(warm_model, zero)
    gravity_vector(warm_model, zero)
    results = {label: bench_robot(label, parameters, rounds)
               for label, parameters in robots()}
    summary = {
        'tau_ratio_vs_pinocchio': max(r['tau_ratio'] for r in results.values()),
        'tau_actuated_ratio_vs_pinocchio': max(r['tau_actuated_ratio']
                                               for r in results.values()),
        'tau_actuated_ratio_vs_plain': max(r['tau_actuated_vs_plain_ratio']
                                           for r in results.values()),
        'mcg_ratio_vs_pinocchio': max(r['mcg_ratio'] for r in results.values()),
        'mass_ratio_vs_pinocchio': max(r['mass_ratio'] for r in results.values()),
        'coriolis_ratio_vs_pinocchio': max(r['coriolis_ratio'] for r in results.values()),
        'gravity_ratio_vs_pinocchio': max(r['gravity_ratio'] for r in results.values()),
        'batch_ratio_vs_pinocchio_loop': max(r['batch_ratio'] for r in results.values()),
        'batch_us_per_sample': max(r['batch_us_per_sample'] for r in results.values()),
        'tau_us': max(r['tau_us'] for r in results.values()),
        'observer_us_per_step': max(r['observer_vs_tau_us'] for r in results.values()),
        'observer_ratio_vs_tau': max(r['observer_vs_tau_ratio'] for r in results.values()),
        'max_abs_error_vs_pinocchio': max(
            r['max_abs_error_vs_pinocchio'] for r in results.values()),
    }
    return {'robots': results, 'summary': summary}


def format_table(report):
    """
    Return the compute results as a readable table.

    :param report: what :func:`run` returned.
    :return: a multi-line string.
    """
    lines = [f'{"robot / operation":<34}{"ours [us]":>12}{"pinocchio [us]":>16}'
             f'{"ratio":>9}']
    names = (('tau', 'tau: inverse_dynamics vs rnea'),
             ('mcg', 'M+C+g: mass_and_coriolis+gravity'),
             ('mass', 'M: mass_matrix vs crba'),
             ('coriolis', 'C: coriolis_matrix vs computeC..'),
             ('gravity', 'g: gravity_vector vs computeG..'),
             ('tau_actuated', 'tau + drives, payload vs rnea'),
             ('tau_actuated_vs_plain', 'tau + drives vs tau (ours)'),
             ('observer_vs_tau', 'observer step vs tau (ours)'))
    for label, result in report['robots'].items():
        lines.append(f'{label} (agrees with Pinocchio to '
                     f'{result["max_abs_error_vs_pinocchio"]:.1e}, the observer to '
                     f'{result["observer_relative_error_vs_pinocchio"]:.1e} relative)')
        for key, title in names:
            lines.append(f'  {title:<32}{result[key + "_us"]:>12.2f}'
                         f'{result[key + "_pinocchio_us"]:>16.2f}{result[key + "_ratio"]:>9.2f}')
        lines.append(f'  {"batch tau, per sample (100k)":<32}'
                     f'{result["batch_us_per_sample"]:>12.3f}'
                     f'{result["batch_pinocchio_loop_us_per_sample"]:>16.3f}'
                     f'{result["batch_ratio"]:>9.2f}')
    return '\n'.join(lines)


def main(argv=None):
    """
    Run the compute benchmark and print the table and a JSON line.

    :param argv: command-line arguments (default: ``sys.argv[1:]``).
    :return: the process exit code.
    """
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--rounds', type=int, default=25, help='timing rounds per operation')
    arguments = parser.parse_args(argv)
    report = run(arguments.rounds)
    print(format_table(report))
    print('COMPUTE_JSON ' + json.dumps(report['summary'], sort_keys=True))
    return 0


if __name__ == '__main__':
    sys.exit(main())
