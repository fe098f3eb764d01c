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
Command-line tool: print M, C, g and tau of a robot parameter file at one joint state.

Usage::

    compute_torques --params-file config/seed_robot.yaml \
        --position=0.8727,0.5236,0.15,1.5708,-0.5236,0.1745 --velocity=0.2,0.3,0,0,0,0

Values are comma-separated, in model joint order, in rad and m (``--degrees``: revolute joints
in degrees); omitted velocities and accelerations are zero. Never imports ROS.
"""

import argparse
import json
import math
import sys

from inverse_dynamics.cli import ArgumentParser, fail, join_negative_values
from inverse_dynamics.dynamics import (
    compile_kernels, COMPILING_MESSAGE, friction_vector, gravity_vector, inverse_dynamics,
    kernels_cached, mass_and_coriolis, TIP_FRAMES, tip_jacobian, wrench_efforts)
from inverse_dynamics.model import ConfigError, model_warnings
from inverse_dynamics.params_file import load_model
import numpy as np

PROGRAM = 'compute_torques'


def _parse_values(text: str, name: str, count: int, what: str) -> np.ndarray:
    try:
        values = [float(item) for item in text.split(',')]
    except ValueError:
        raise ConfigError(f'--{name}: expected {count} comma-separated numbers, '
                          f'got {text!r}') from None
    if len(values) != count:
        raise ConfigError(f'--{name}: expected {count} values ({what}), got {len(values)}: '
                          f'{text!r}')
    if not all(math.isfinite(value) for value in values):
        raise ConfigError(f'--{name}: values must be finite, got {text!r}')
    return np.array(values)


VALUE_OPTIONS = ('--position', '--velocity', '--acceleration', '--wrench')


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``compute_torques``."""
    parser = ArgumentParser(
        prog=PROGRAM, value_options=VALUE_OPTIONS,
        description='Print the joint-space inertia matrix M, the Coriolis matrix C, the gravity '
                    'vector g, the friction efforts f and tau = M qdd + C qd + g + f of a robot '
                    "at one state (M with the drives' armature, the payload of the robot file).",
        epilog='Values are comma-separated, e.g. --position=-0.5,0.2 (units: rad, m, s).')
    parser.add_argument('--params-file', required=True, metavar='FILE',
                        help="robot parameter YAML file (the node's --params-file)")
    parser.add_argument('--position', required=True, metavar='Q',
                        help='joint positions, comma-separated, model joint order [rad | m]')
    parser.add_argument('--velocity', metavar='QD',
                        help='joint velocities [rad/s | m/s] (default: zeros)')
    parser.add_argument('--acceleration', metavar='QDD',
                        help='joint accelerations [rad/s^2 | m/s^2] (default: zeros)')
    parser.add_argument('--degrees', action='store_true',
                        help='revolute joint values are in degrees (deg, deg/s, deg/s^2)')
    parser.add_argument('--precision', type=int, default=4, metavar='N',
                        help='decimals in the text output (default: 4)')
    parser.add_argument('--wrench', metavar='W',
                        help='fx,fy,fz,tx,ty,tz [N, N m]: a wrench the last link exerts at its '
                        'joint frame origin; tau gains J^T w')
    parser.add_argument('--wrench-frame', choices=TIP_FRAMES, default='tip',
                        help="the wrench's axes: the last joint frame's (tip, default) or the "
                        "base's")
    parser.add_argument('--jacobian', action='store_true',
                        help="also print J, the last joint frame origin's 6 x N geometric "
                        'Jacobian (linear rows first), in --wrench-frame axes')
    parser.add_argument('--json', action='store_true',
                        help='print one JSON object (joint_names, M, C, g, friction, tau, and '
                        'jacobian, wrench_efforts when asked for; full precision)')
    return parser


def _format_matrix(matrix: np.ndarray, precision: int) -> str:
    return np.array2string(matrix, precision=precision, floatmode='fixed', suppress_small=True,
                           max_line_width=200, sign=' ')


def main(argv=None) -> int:
    """
    Run the tool.

    :param argv: arguments without the program name (default: ``sys.argv[1:]``).
    :return: the exit code: 0 on success, 1 on a configuration or value error.
    """
    arguments = sys.argv[1:] if argv is None else argv
    args = build_parser().parse_args(join_negative_values(arguments, VALUE_OPTIONS))
    if args.precision < 0:
        return fail(PROGRAM, '--precision: must be >= 0')
    try:
        model = load_model(args.params_file)
        zeros = ','.join(['0'] * model.dof)
        joints = f'joints {", ".join(model.joint_names)}'
        q = _parse_values(args.position, 'position', model.dof, joints)
        qd = _parse_values(args.velocity or zeros, 'velocity', model.dof, joints)
        qdd = _parse_values(args.acceleration or zeros, 'acceleration', model.dof, joints)
        wrench = None if args.wrench is None else _parse_values(
            args.wrench, 'wrench', 6, 'fx, fy, fz [N], tx, ty, tz [N m]')
    except ConfigError as error:
        return fail(PROGRAM, error)
    for warning in model_warnings(model):
        print(f'{PROGRAM}: warning: {warning}', file=sys.stderr)
    if args.degrees:
        revolute = model.revolute_mask
        for values in (q, qd, qdd):
            values[revolute] = np.radians(values[revolute])

    if not kernels_cached():
        print(f'{PROGRAM}: {COMPILING_MESSAGE}', file=sys.stderr, flush=True)
        compile_kernels()
    mass, coriolis = mass_and_coriolis(model, q, qd)
    # (text label, JSON key, value), in the order they are printed
    results = [('M', 'M', mass), ('C', 'C', coriolis), ('g', 'g', gravity_vector(model, q)),
               ('f', 'friction', friction_vector(model, qd))]
    tau = inverse_dynamics(model, q, qd, qdd)
    if wrench is not None:
        from_wrench = wrench_efforts(model, q, wrench, args.wrench_frame)
        results.append(('J^T w', 'wrench_efforts', from_wrench))
        tau = tau + from_wrench
    results.append(('tau', 'tau', tau))
    if args.jacobian:
        results.append(('J', 'jacobian', tip_jacobian(model, q, args.wrench_frame)))
    if args.json:
        document = {'joint_names': list(model.joint_names)}
        document.update((key, value.tolist()) for _, key, value in results)
        print(json.dumps(document))
        return 0
    print('joints: ' + ' '.join(model.joint_names))
    for label, _, value in results:
        text = _format_matrix(value, args.precision)
        print(f'{label} =\n{text}' if value.ndim == 2 else f'{label} = {text}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
