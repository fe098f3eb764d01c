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
Draw doc/physics.png: the seed arm in the simulated plant, with and without the node's efforts.

Left, the seed arm released at rest (MuJoCo, RK4, 1 kHz): without efforts it falls; with the
node's gravity compensation (its shipped defaults, computed by the node's own per-message step
from each measured joint state) it stays where it was. Right, a PD tracking a smooth
reference: alone, and with the node's feed-forward of the planned trajectory (the efforts its
trajectory path fills into the points). Everything runs in process, without DDS; the figures
printed are the ones drawn. ``test_physics_picture`` runs it and compares with the committed
picture.

Run: ``python scripts/physics_picture.py [OUTPUT]`` (default doc/physics.png).
"""

import array
from pathlib import Path
import sys
from types import SimpleNamespace

from inverse_dynamics import load_model, mass_matrix, SimulatedArm
from inverse_dynamics.mathematics.differentiation import Differentiator
from inverse_dynamics.node.configuration import check_options
from inverse_dynamics.node.joint_step import JointStep
from inverse_dynamics.node.trajectory_step import TrajectoryStep
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUTPUT = ROOT / 'doc' / 'physics.png'
MODEL = load_model(ROOT / 'config' / 'seed_robot.yaml')
Q0 = np.array([0.3, -0.5, 0.1, 0.4, -0.2, 0.7])
SECONDS = 3.0
AMPLITUDE, FREQUENCY, BANDWIDTH = 0.3, 0.5, 20.0  # [rad | m], [Hz], [rad/s] of the PD


def _joint_state(arm, stamp_ns):
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    return SimpleNamespace(name=list(arm.joint_names), position=array.array('d', arm.position),
                           velocity=array.array('d', arm.velocity), effort=array.array('d'),
                           header=SimpleNamespace(stamp=SimpleNamespace(sec=sec,
                                                                        nanosec=nanosec)))


def released(compensated: bool) -> np.ndarray:
    """Return the largest |q - q0| per step of the released arm, with or without the node."""
    options = check_options({}, 'physics_picture')
    buffers = [array.array('d', bytes(8 * MODEL.dof)) for _ in range(4)]
    step = JointStep(MODEL, options, *buffers)
    command = np.frombuffer(buffers[3], dtype=np.float64)
    differentiator = Differentiator(MODEL.dof)
    arm = SimulatedArm(MODEL, initial_positions=Q0)
    deviations = []
    for index in range(int(SECONDS * 1000)):
        if compensated:
            assert step.compute(_joint_state(arm, index * 1_000_000), differentiator) is None
        arm.step(command if compensated else None)
        deviations.append(np.abs(arm.position - Q0).max())
    return np.array(deviations)


def reference(times):
    """Return r, rd, rdd of q0 + A (1 - cos w t) at ``times``, shape (times, dof)."""
    w = 2.0 * np.pi * FREQUENCY
    t = np.asarray(times)[:, None]
    ones = np.ones(MODEL.dof)
    return (Q0 + AMPLITUDE * (1.0 - np.cos(w * t)) * ones, AMPLITUDE * w * np.sin(w * t) * ones,
            AMPLITUDE * w * w * np.cos(w * t) * ones)


def feed_forward(times) -> np.ndarray:
    """Return the efforts the node's trajectory path fills into the planned reference."""
    positions, velocities, accelerations = reference(times)
    points = [SimpleNamespace(positions=array.array('d', p), velocities=array.array('d', v),
                              accelerations=array.array('d', a), effort=array.array('d'))
              for p, v, a in zip(positions, velocities, accelerations)]
    message = SimpleNamespace(joint_names=list(MODEL.joint_names), points=points)
    assert TrajectoryStep(MODEL, check_options({}, 'physics_picture')).compute(message) is None
    return np.array([point.effort for point in points])


def tracking_errors(with_feed_forward: bool) -> np.ndarray:
    """Return the largest |q - r| per step of the PD, alone or with the node's feed-forward."""
    times = np.arange(int(SECONDS * 1000)) * 0.001
    targets, rates, _ = reference(times)
    efforts = feed_forward(times) if with_feed_forward else np.zeros((len(times), MODEL.dof))
    mass = mass_matrix(MODEL, Q0)
    stiffness, damping = BANDWIDTH ** 2 * mass, 2.0 * BANDWIDTH * mass
    arm = SimulatedArm(MODEL, initial_positions=Q0)
    errors = []
    after, _, _ = reference(times + 0.001)
    for index in range(len(times)):
        arm.step(stiffness @ (targets[index] - arm.position)
                 + damping @ (rates[index] - arm.velocity) + efforts[index])
        errors.append(np.abs(arm.position - after[index]).max())
    return np.array(errors)


def main(argv=None) -> int:
    """Compute the four runs, print their figures and draw the picture."""
    argv = sys.argv[1:] if argv is None else argv
    output = Path(argv[0]) if argv else OUTPUT
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot

    falls, held = released(False), released(True)
    alone, with_feed_forward = tracking_errors(False), tracking_errors(True)
    times = np.arange(1, len(falls) + 1) * 0.001
    print(f'released seed arm, {SECONDS:g} s: falls {falls.max():.3g} rad without efforts, '
          f'drifts {held.max():.2e} rad with the gravity compensation of the node')
    print(f'PD tracking error: {alone.max():.3g} rad alone, {with_feed_forward.max():.3g} rad '
          f'with the feed-forward of the node ({alone.max() / with_feed_forward.max():.0f}x)')

    figure, (left, right) = pyplot.subplots(1, 2, figsize=(10, 3.6), dpi=100)
    left.plot(times, falls, color='#c0392b', label='no efforts: it falls')
    left.plot(times, held, color='#1f4e96', linewidth=2,
              label=f'gravity compensation of the node: drift {held.max():.0e} rad')
    left.set_title('Seed arm released at rest (MuJoCo, 1 kHz)')
    left.set_xlabel('time [s]')
    left.set_ylabel('largest |q - q0| [rad | m]')
    left.legend(loc='upper left', fontsize=9)
    right.semilogy(times, alone, color='#c0392b', label='PD alone')
    right.semilogy(times, with_feed_forward, color='#1f4e96',
                   label='PD + trajectory feed-forward of the node')
    ratio = alone.max() / with_feed_forward.max()
    right.set_title(f'A PD tracking a motion: {ratio:.0f}x closer with feed-forward')
    right.set_xlabel('time [s]')
    right.set_ylabel('largest |q - r| [rad | m]')
    right.set_ylim(1e-6, 1.0)
    right.legend(loc='lower right', fontsize=9)
    for axes in (left, right):
        axes.grid(True, alpha=0.3)
    figure.tight_layout()
    figure.savefig(output, metadata={'Software': None})
    print(f'wrote {output}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
