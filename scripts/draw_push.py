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
Draw doc/external_torques.png: a push on UR5 as the external-torque observer sees it.

UR5 (its URDF) in the simulated plant (MuJoCo, RK4, 1 kHz), held at rest by a PD with gravity
compensation, is pushed at ``tool0`` with 10 N along the tool's x axis and 0.1 N m about its
z axis from 1.0 s to 1.6 s. The observer (K = 50 1/s) reads the joint state a torque-sensing
driver reports, with 1e-3 rad/s of velocity noise and 0.05 N m of effort noise. Left: r of the
three largest joints, J^T F of the push, the thresholds of 3 x the floor measured before the
push (the largest |r| from 0.2 s to 1.0 s) and where the push is detected. Right: the wrench
at ``tool0`` that explains r. The floors of K = 20, 50 and 100 1/s over the same noise are
measured and printed too. Everything runs in process; the figures printed are the ones drawn.
``test_push_picture`` runs it and compares with the committed picture.

Run: ``python scripts/draw_push.py [OUTPUT]`` (default doc/external_torques.png).
"""

import importlib.metadata
from pathlib import Path
import sys

from inverse_dynamics import (
    CollisionDetector, external_wrench, frame_jacobian, inverse_dynamics, mass_matrix,
    model_from_urdf, MomentumObserver, SimulatedArm)
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUTPUT = ROOT / 'doc' / 'external_torques.png'
Q0 = np.array([0.3, -1.0, 1.2, -0.5, 0.8, 0.1])  # [rad]
FRAME = 'tool0'
PUSH = np.array([10.0, 0.0, 0.0, 0.0, 0.0, 0.1])  # [N, N m] in tool0's axes
START, END, SECONDS = 1.0, 1.6, 2.2  # [s]
NOISE = (0.0, 1e-3, 0.05)  # position [rad], velocity [rad/s], effort [N m]
GAIN = 50.0  # [1/s]
BANDWIDTH = 20.0  # [rad/s] of the holding PD


def ur5():
    """Return UR5's model, read from the example-robot-data package's URDF."""
    robots = importlib.metadata.distribution('example-robot-data').locate_file(
        'cmeel.prefix/share/example-robot-data/robots')
    path = Path(robots) / 'ur_description' / 'urdf' / 'ur5_robot.urdf'
    return model_from_urdf(path.read_text(encoding='utf-8'), source='ur5_robot.urdf')


def run(model, gains, push=True, seed=3):
    """
    Return the run: times, r per gain, J^T F, the wrench at tool0 (first gain) per step.

    The arm is held and (if ``push``) pushed; every observer reads the same noisy samples.
    """
    arm = SimulatedArm(model, initial_positions=Q0, noise=NOISE, seed=seed)
    zero = np.zeros(model.dof)
    mass = mass_matrix(model, Q0)
    stiffness, damping = BANDWIDTH ** 2 * mass, 2.0 * BANDWIDTH * mass
    observers = [MomentumObserver(model, gain) for gain in gains]
    times, estimates, expected, wrenches = [], [], [], []
    for _ in range(int(round(SECONDS * 1000))):
        if push and abs(arm.time - START) < 1e-9:
            arm.set_wrench(FRAME, PUSH[:3], PUSH[3:], axes='link')
        if push and abs(arm.time - END) < 1e-9:
            arm.clear_wrench()
        q, qd = arm.position, arm.velocity
        arm.step(inverse_dynamics(model, q, zero, zero) + stiffness @ (Q0 - q) - damping @ qd)
        measured = arm.measure()
        rows = [observer.update(measured.time, measured.position, measured.velocity,
                                measured.effort) for observer in observers]
        pushing = push and START < measured.time <= END + 1e-9
        times.append(measured.time)
        estimates.append(rows)
        expected.append(frame_jacobian(model, arm.position, FRAME, 'frame').T @ PUSH
                        if pushing else zero)
        wrenches.append(external_wrench(model, measured.position, rows[0], FRAME, 'frame'))
    return (np.array(times), np.array(estimates), np.array(expected), np.array(wrenches))


def main(argv=None) -> int:
    """Simulate, print the figures and draw the picture."""
    argv = sys.argv[1:] if argv is None else argv
    output = Path(argv[0]) if argv else OUTPUT
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot

    model = ur5()
    gains = (GAIN, 20.0, 100.0)
    times, estimates, expected, wrenches = run(model, gains)
    before = (times >= 0.2) & (times <= START)
    floors = np.abs(estimates[before]).max(axis=0)  # (gain, joint)
    for gain, floor in zip(gains, floors):
        print(f'floor at K = {gain:g} 1/s: largest |r| {floor.max():.3g} N m without contact '
              f'({", ".join(f"{value:.3g}" for value in floor)})')
    r = estimates[:, 0]
    thresholds = 3.0 * floors[0]
    detector = CollisionDetector(model.joint_names, thresholds, hold=0.1)
    detected = None
    for t, row in zip(times, r):
        if detector.update(int(round(t * 1e9)), row) == 'started' and detected is None:
            detected = detector.current
    delay = (detected.time - START) * 1e3
    late = (times > START + 0.3) & (times <= END)
    mean_error = np.abs(r[late].mean(axis=0) - expected[late].mean(axis=0)).max()
    force_error = np.abs(wrenches[late].mean(axis=0) - PUSH).max()
    print(f'push of 10 N + 0.1 N m at {FRAME}: detected after {delay:.0f} ms at 3 x the floor '
          f'({detected.joint}); mean of r over the last 0.3 s within {mean_error:.3g} N m of '
          f'J^T F; mean wrench within {force_error:.3g} of the push')

    figure, (left, right) = pyplot.subplots(1, 2, figsize=(10, 3.8), dpi=100)
    colours = ('#1f4e96', '#c0392b', '#2e8b57')
    shown = np.argsort(-np.abs(expected).max(axis=0))[:3]
    for colour, joint in zip(colours, shown):
        name = model.joint_names[joint]
        left.plot(times, r[:, joint], color=colour, linewidth=1.0, label=f'r, {name}')
        left.plot(times, expected[:, joint], color=colour, linestyle='--', linewidth=1.4,
                  label=f'J^T F, {name}')
        left.axhline(thresholds[joint], color=colour, linestyle=':', linewidth=0.9)
        left.axhline(-thresholds[joint], color=colour, linestyle=':', linewidth=0.9)
    left.axvline(detected.time, color='#555555', linewidth=1.0)
    left.text(detected.time + 0.02, 0.04, f'detected {delay:.0f} ms after the push',
              transform=left.get_xaxis_transform(), fontsize=8, color='#555555')
    left.set_title(f'UR5 pushed at {FRAME}: observer K = {GAIN:g} 1/s, noisy joint states',
                   fontsize=10)
    left.set_xlabel('time [s]')
    left.set_ylabel('external effort [N m]')
    left.set_xlim(0.0, 3.0)  # room for the legend on the right
    left.legend(loc='center right', fontsize=7, ncol=1)
    for index, (label, colour) in enumerate((('fx', '#1f4e96'), ('fy', '#c0392b'),
                                             ('fz', '#2e8b57'))):
        right.plot(times, wrenches[:, index], color=colour, linewidth=1.0, label=label)
    applied = np.where((times > START) & (times <= END + 1e-9), PUSH[0], 0.0)
    right.plot(times, applied, color='#000000', linestyle='--', linewidth=1.2,
               label='applied fx')
    right.set_title(f'Force at {FRAME} that explains r (its own axes)', fontsize=10)
    right.set_xlabel('time [s]')
    right.set_ylabel('force [N]')
    right.legend(loc='upper left', fontsize=8)
    for axes in (left, right):
        axes.grid(True, alpha=0.3)
    figure.tight_layout()
    figure.savefig(output, metadata={'Software': None})
    print(f'wrote {output}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
