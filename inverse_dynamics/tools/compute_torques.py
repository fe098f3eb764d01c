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
    compute_torques --params-file config/seed_robot.yaml --symbolic [--symbolic-parameters]
        [--latex | --json] [--jacobians]
    compute_torques --params-file ur5_robot.urdf --position=0,-1,1,0,1,0 --jacobian --frame tool0

Values are comma-separated, in model joint order, in rad and m (``--degrees``: revolute joints
in degrees); omitted velocities and accelerations are zero. ``--symbolic`` derives M(q),
C(q, qd) and g(q) in closed form instead (:mod:`inverse_dynamics.mathematics.symbolic`, sympy);
``--jacobians`` adds each link's centre-of-mass Jacobians; ``--jacobian`` the 6 x N Jacobian of
a frame (``--frame``: a joint's, or with a URDF a link fixed to one at an offset). Never
imports ROS.
"""

import argparse
import json
import math
import sys

from inverse_dynamics.mathematics import symbolic
from inverse_dynamics.mathematics.compilation import (
    compile_kernels, idle_cores, report_compiles)
from inverse_dynamics.mathematics.dynamics import (
    frame_jacobian, friction_vector, gravity_vector, mass_and_coriolis, named_frame, prepare,
    TIP_FRAMES, wrench_efforts)
from inverse_dynamics.mathematics.kinematics import kinematics_dict, kinematics_text
from inverse_dynamics.mathematics.model import ConfigError, model_warnings
from inverse_dynamics.robot_files.params_file import load_model
from inverse_dynamics.robot_files.urdf import model_from_urdf
from inverse_dynamics.tools.cli import ArgumentParser, fail, join_negative_values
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
                        help="robot parameter YAML file (the node's --params-file), or a URDF "
                        '(a .urdf file: its chain from the root to the single leaf, its links '
                        'as frames)')
    parser.add_argument('--position', metavar='Q',
                        help='joint positions, comma-separated, model joint order [rad | m] '
                        '(required, except with --symbolic)')
    parser.add_argument('--velocity', metavar='QD',
                        help='joint velocities [rad/s | m/s] (default: zeros)')
    parser.add_argument('--acceleration', metavar='QDD',
                        help='joint accelerations [rad/s^2 | m/s^2] (default: zeros)')
    parser.add_argument('--degrees', action='store_true',
                        help='revolute joint values are in degrees (deg, deg/s, deg/s^2)')
    parser.add_argument('--precision', type=int, metavar='N',
                        help='decimals in the text output (default: 4)')
    parser.add_argument('--wrench', metavar='W',
                        help='fx,fy,fz,tx,ty,tz [N, N m]: a wrench the last link exerts at its '
                        'joint frame origin; tau gains J^T w')
    parser.add_argument('--wrench-frame', choices=TIP_FRAMES, default='tip',
                        help="the wrench's axes: the last joint frame's (tip, default) or the "
                        "base's")
    parser.add_argument('--jacobian', action='store_true',
                        help="also print J, the 6 x N geometric Jacobian of --frame's origin "
                        "(linear rows first), in --wrench-frame axes (tip: the frame's own)")
    parser.add_argument('--frame', metavar='NAME', default='',
                        help="with --jacobian: the frame (a joint's, or with a URDF a link "
                        "fixed to one, such as tool0; default: the last joint's)")
    parser.add_argument('--jacobians', action='store_true',
                        help="also print each link's frame, centre of mass p_i and its linear "
                        'and angular Jacobians Jv_i, Jw_i (3 x N, base axes), as the seed '
                        'document lists them: at --position, or in closed form with --symbolic')
    parser.add_argument('--json', action='store_true',
                        help='print one JSON object (joint_names, M, C, g, friction, tau, and '
                        'jacobian, wrench_efforts, links when asked for; full precision; with '
                        '--symbolic: M, C, g as sympy strings, symbols, and links)')
    symbolic_options = parser.add_argument_group(
        'closed form (needs sympy)',
        'M(q), C(q, qd) and g(q) as expressions in q1..qN and qd1..qdN, C from the Christoffel '
        'symbols of M, as the seed document derives them. Progress lines go to stderr.')
    symbolic_options.add_argument('--symbolic', action='store_true',
                                  help='print the closed form instead of numbers at a state')
    symbolic_options.add_argument('--symbolic-parameters', action='store_true',
                                  help='keep masses, lengths, inertias and armatures as named '
                                  'symbols (m1, ox2, cx2, Izz1, Ia1, ...; listed with their '
                                  'values and keys) instead of the numbers of the file')
    symbolic_options.add_argument('--latex', action='store_true',
                                  help='print a LaTeX align* block instead of text')
    return parser


# Options of the numeric output that --symbolic does not take.
_NUMERIC_ONLY = ('position', 'velocity', 'acceleration', 'wrench', 'degrees', 'jacobian',
                 'frame', 'precision')


def _check_combination(parser, args) -> None:
    """Exit with a usage error for options that do not go together."""
    if args.symbolic:
        given = [name for name in _NUMERIC_ONLY
                 if getattr(args, name) not in (None, False, '')]
        if given:
            parser.error(f'--{given[0]}: not used with --symbolic (the closed form holds every '
                         'state)')
        if args.latex and args.json:
            parser.error('--latex and --json: choose one')
        return
    if args.position is None:
        parser.error('the following arguments are required: --position (or --symbolic)')
    if args.frame and not args.jacobian:
        parser.error('--frame: only with --jacobian')
    for name in ('symbolic_parameters', 'latex'):
        if getattr(args, name):
            parser.error(f'--{name.replace("_", "-")}: only with --symbolic')


def _load(path: str):
    """Return the model of a robot parameter file, or of a URDF (a ``.urdf`` file)."""
    if not path.lower().endswith('.urdf'):
        return load_model(path)
    try:
        with open(path, 'rb') as stream:
            xml = stream.read()
    except OSError as error:
        raise ConfigError(f'{path}: cannot read the URDF: {error.strerror}') from error
    return model_from_urdf(xml, source=path)


def _progress(line: str) -> None:
    print(f'{PROGRAM}: {line}', file=sys.stderr, flush=True)


def _symbolic(args, model) -> int:
    """Print the closed form of the model's M, C, g (and Jacobians)."""
    symbolic.require_sympy()
    dynamics = symbolic.symbolic_dynamics(model, args.symbolic_parameters, progress=_progress)
    jacobians = None
    if args.jacobians:
        jacobians = symbolic.symbolic_jacobians(model, args.symbolic_parameters,
                                                progress=_progress)
    if args.json:
        document = symbolic.dynamics_dict(dynamics)
        if jacobians is not None:
            document['links'] = symbolic.jacobians_dict(jacobians)['links']
        print(json.dumps(document))
        return 0
    text, jacobians_text = ((symbolic.dynamics_latex, symbolic.jacobians_latex) if args.latex
                            else (symbolic.dynamics_text, symbolic.jacobians_text))
    print(text(dynamics))
    if jacobians is not None:
        print(jacobians_text(jacobians))
    return 0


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
    parser = build_parser()
    args = parser.parse_args(join_negative_values(arguments, VALUE_OPTIONS))
    _check_combination(parser, args)
    args.precision = 4 if args.precision is None else args.precision
    if args.precision < 0:
        return fail(PROGRAM, '--precision: must be >= 0')
    if args.symbolic:
        try:
            model = _load(args.params_file)
            for warning in model_warnings(model):
                print(f'{PROGRAM}: warning: {warning}', file=sys.stderr)
            return _symbolic(args, model)
        except ConfigError as error:
            return fail(PROGRAM, error)
    try:
        model = _load(args.params_file)
        zeros = ','.join(['0'] * model.dof)
        joints = f'joints {", ".join(model.joint_names)}'
        q = _parse_values(args.position, 'position', model.dof, joints)
        qd = _parse_values(args.velocity or zeros, 'velocity', model.dof, joints)
        qdd = _parse_values(args.acceleration or zeros, 'acceleration', model.dof, joints)
        wrench = None if args.wrench is None else _parse_values(
            args.wrench, 'wrench', 6, 'fx, fy, fz [N], tx, ty, tz [N m]')
        try:
            named_frame(model, args.frame)
        except ValueError as error:
            raise ConfigError(f'--{error}') from error
    except ConfigError as error:
        return fail(PROGRAM, error)
    for warning in model_warnings(model):
        print(f'{PROGRAM}: warning: {warning}', file=sys.stderr)
    if args.degrees:
        revolute = model.revolute_mask
        for values in (q, qd, qdd):
            values[revolute] = np.radians(values[revolute])

    # After an install, the first run compiles its kernels (a process per idle core) and says so
    # (the Jacobian's on its first call); later runs load them from the disk cache.
    report_compiles(_progress)
    compile_kernels(['one state'], processes=idle_cores(2))
    mass, coriolis = mass_and_coriolis(model, q, qd)
    # (text label, JSON key, value), in the order they are printed
    results = [('M', 'M', mass), ('C', 'C', coriolis), ('g', 'g', gravity_vector(model, q)),
               ('f', 'friction', friction_vector(model, qd))]
    # inverse_dynamics() but with g's kernel (the RNEA with the friction at qd): one compile less
    tau = np.empty(model.dof)
    prepare(model).inverse_dynamics_into(q, qd, qdd, qd, tau)
    if wrench is not None:
        from_wrench = wrench_efforts(model, q, wrench, args.wrench_frame)
        results.append(('J^T w', 'wrench_efforts', from_wrench))
        tau = tau + from_wrench
    results.append(('tau', 'tau', tau))
    if args.jacobian:
        axes = 'frame' if args.wrench_frame == 'tip' else 'base'
        results.append(('J', 'jacobian', frame_jacobian(model, q, args.frame, axes)))
    if args.json:
        document = {'joint_names': list(model.joint_names)}
        document.update((key, value.tolist()) for _, key, value in results)
        if args.jacobians:
            document['links'] = kinematics_dict(model, q)['links']
        print(json.dumps(document))
        return 0
    print('joints: ' + ' '.join(model.joint_names))
    for label, _, value in results:
        text = _format_matrix(value, args.precision)
        print(f'{label} =\n{text}' if value.ndim == 2 else f'{label} = {text}')
    if args.jacobians:
        # Without its first line, which repeats the joints.
        print(kinematics_text(model, q, args.precision).split('\n', 1)[1])
    return 0


if __name__ == '__main__':
    sys.exit(main())
