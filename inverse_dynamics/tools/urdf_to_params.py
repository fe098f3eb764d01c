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
Command-line tool: convert the serial chain of a URDF into the node's parameter YAML file.

Usage::

    urdf_to_params robot.urdf [--base LINK] [--tip LINK] [--output FILE] [--gravity x,y,z]

The file it writes is what ``--params-file`` and
:func:`inverse_dynamics.robot_files.params_file.load_model` read: numbers at full precision, every
    array element a float (rcl's parameter parser wants
homogeneous arrays), and a header comment naming the URDF and what the conversion did. Never
imports ROS.
"""

import argparse
import os
import sys

from inverse_dynamics.mathematics.model import (
    check_gravity, ConfigError, DEFAULT_GRAVITY, model_to_parameters, model_warnings)
from inverse_dynamics.offline.outputs import Outputs, write_text_file
from inverse_dynamics.robot_files.params_file import float_text, format_parameter_file
from inverse_dynamics.robot_files.urdf import convert_urdf
from inverse_dynamics.tools.cli import ArgumentParser, fail, join_negative_values

PROGRAM = 'urdf_to_params'


def _parse_gravity(text: str):
    try:
        return check_gravity([float(part) for part in text.split(',')], '--gravity').tolist()
    except ValueError as error:  # a ConfigError of the check, or float() of a non-number
        raise ConfigError(f'--gravity: expected 3 comma-separated finite numbers x,y,z '
                          f'[m/s^2], got {text!r}') from error


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``urdf_to_params``."""
    parser = ArgumentParser(
        prog=PROGRAM, value_options=('--gravity',),
        description='Convert the serial chain of a URDF (from --base to --tip) into the '
                    'inverse_dynamics parameter YAML file: fixed joints are merged, movable '
                    'joints past the tip are locked at zero and their bodies lumped into the '
                    'tip link.',
        epilog='Units: m, rad, kg, kg m^2, m/s^2. Example: urdf_to_params robot.urdf '
               '--tip tool0 --gravity=0,0,-9.81 --output config/robot.yaml')
    parser.add_argument('urdf', metavar='URDF',
                        help='the URDF file (already processed by xacro); - reads stdin')
    parser.add_argument('--base', metavar='LINK', help='first link of the chain '
                        '(default: the URDF root link)')
    parser.add_argument('--tip', metavar='LINK', help='last link of the chain (default: the '
                        'end of the only movable path; with several, they are listed)')
    parser.add_argument('--output', '-o', metavar='FILE',
                        help='write the YAML to FILE instead of stdout')
    default = ','.join(str(value) for value in DEFAULT_GRAVITY)
    parser.add_argument('--gravity', metavar='X,Y,Z', default=default,
                        help=f'gravity in the base link frame [m/s^2] (default: {default})')
    parser.add_argument('--no-friction', action='store_true',
                        help="leave out the joints' <dynamics damping friction> (otherwise "
                        'friction.viscous and friction.coulomb)')
    return parser


def _read(path: str):
    if path == '-':
        return sys.stdin.buffer.read(), '<stdin>'
    name = os.path.basename(path)
    try:
        with open(path, 'rb') as stream:
            return stream.read(), name
    except OSError as error:
        raise ConfigError(f'{name}: cannot read: {error.strerror}') from error


def main(argv=None) -> int:
    """
    Run the tool.

    :param argv: arguments without the program name (default: ``sys.argv[1:]``).
    :return: the exit code: 0 on success, 1 on an error (one line on stderr).
    """
    args = build_parser().parse_args(join_negative_values(
        sys.argv[1:] if argv is None else argv, ('--gravity',)))
    try:
        with Outputs() as outputs:
            if args.output:
                outputs.add(args.output, '--output')
            model = _convert(args)
            outputs.commit()
        if args.output:
            print(f'wrote {args.output}')
    except ConfigError as error:
        return fail(PROGRAM, error)
    for warning in model_warnings(model):
        print(f'{PROGRAM}: warning: {warning}', file=sys.stderr)
    return 0


def _convert(args):
    """Write the robot file (or print it); return the model."""
    gravity = _parse_gravity(args.gravity)
    xml, name = _read(args.urdf)
    model, notes = convert_urdf(xml, args.base, args.tip, gravity, name,
                                friction=not args.no_friction)
    command = [PROGRAM, name if args.urdf != '-' else '-']
    if args.base:
        command += ['--base', args.base]
    if args.tip:
        command += ['--tip', args.tip]
    command.append('--gravity=' + ','.join(float_text(value) for value in gravity))
    if args.no_friction:
        command.append('--no-friction')
    comments = [
        f'Robot model for the inverse_dynamics node, converted from the URDF {name}.',
        f'Generated by: {" ".join(command)}',
        'Units: m, rad, kg, kg m^2 (inertia about the CoM, in the joint frame; armature), '
        'm/s^2 (gravity, in the base link frame), N m or N (effort_limit, '
        'friction.coulomb), N m s/rad or N s/m (friction.viscous).',
        'Conversion notes:',
    ] + [f'  - {note}' for note in notes]
    text = format_parameter_file(model_to_parameters(model), comments)
    if args.output:
        write_text_file(args.output, text)
    else:
        sys.stdout.write(text)
    return model


if __name__ == '__main__':
    sys.exit(main())
