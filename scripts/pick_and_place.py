#!/usr/bin/env python3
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

"""
The motor-sizing example: the seed arm's rigid variant upright with drives, and two plans.

Writes into DIRECTORY (created if missing): ``scara.yaml``, config/seed_robot_rigid.yaml with
gravity along -z (the direction of its joint axes, as a SCARA is mounted) and per joint a
candidate drive (effort_limit, viscous and Coulomb friction); ``pick_fast.csv`` and
``pick_slow.csv``, a rest-to-rest pick-and-place move in 0.6 s and 0.9 s with a quintic time
law, sampled at 1 kHz with its exact velocities and accelerations. doc/offline_tools.md and
doc/motor_sizing.md run torque_profile on them.

Run: ``python scripts/pick_and_place.py DIRECTORY``.
"""

import argparse
from pathlib import Path
import sys

from inverse_dynamics.offline.csv_files import write_csv
import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
# Candidate drives: peak effort [N m | N], viscous [N m s/rad | N s/m], Coulomb [N m | N].
DRIVES = {'joint1': (6.0, 0.3, 0.5), 'joint2': (4.0, 0.2, 0.3), 'joint3': (60.0, 5.0, 4.0),
          'joint4': (0.6, 0.01, 0.02), 'joint5': (0.6, 0.01, 0.02), 'joint6': (0.1, 0.005, 0.01)}
START = np.array([-0.6, 1.2, 0.05, 0.0, 0.0, 0.0])  # [rad, rad, m, rad, rad, rad]
GOAL = np.array([0.9, -0.9, 0.15, 1.5, -0.8, 0.6])
PLANS = {'fast': 0.6, 'slow': 0.9}  # [s]


def write_robot(path: Path) -> list:
    """Write the upright seed arm with its drives to ``path``; return its joint names."""
    robot = yaml.safe_load((ROOT / 'config' / 'seed_robot_rigid.yaml').read_text())
    arm = robot['/**']['ros__parameters']
    arm['gravity'] = [0.0, 0.0, -9.81]
    for joint, (peak, viscous, coulomb) in DRIVES.items():
        arm[joint].update(effort_limit=peak, friction={'viscous': viscous, 'coulomb': coulomb})
        # Real bodies (no warning): ixx and iyy do not enter a SCARA's dynamics.
        izz = arm[joint]['inertia']['izz']
        arm[joint]['inertia'].update(ixx=izz / 2, iyy=izz / 2)
    path.write_text(yaml.safe_dump(robot))
    return arm['joints']


def write_plan(path: Path, joints, duration: float) -> None:
    """Write the move in ``duration`` seconds: s(u) = 10 u^3 - 15 u^4 + 6 u^5, u = t / T."""
    time = np.linspace(0.0, duration, round(duration * 1000) + 1)
    u = time / duration
    rates = {'position': 10 * u**3 - 15 * u**4 + 6 * u**5,
             'velocity': (30 * u**2 - 60 * u**3 + 30 * u**4) / duration,
             'acceleration': (60 * u - 180 * u**2 + 120 * u**3) / duration**2}
    columns = {f'{kind}.{joint}': (kind == 'position') * START[k] + rate * (GOAL - START)[k]
               for kind, rate in rates.items() for k, joint in enumerate(joints)}
    write_csv(path, time, columns)


def main(argv=None) -> int:
    """Write the robot file and both plans into the directory given."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('directory', type=Path)
    directory = parser.parse_args(argv).directory
    directory.mkdir(parents=True, exist_ok=True)
    joints = write_robot(directory / 'scara.yaml')
    print(f'wrote {directory / "scara.yaml"}')
    for name, duration in PLANS.items():
        write_plan(directory / f'pick_{name}.csv', joints, duration)
        print(f'wrote {directory / f"pick_{name}.csv"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
