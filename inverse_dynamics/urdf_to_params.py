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

The file it writes is what ``--params-file`` and :func:`inverse_dynamics.model.load_model`
read: numbers at full precision, every array element a float (rcl's parameter parser wants
homogeneous arrays), and a header comment naming the URDF and what the conversion did. Never
imports ROS.
"""

import argparse
import json
import math
import os
import re
import sys
import textwrap

from inverse_dynamics.model import (
    ConfigError, DEFAULT_GRAVITY, flatten_parameters, model_from_parameters, model_warnings,
    NODE_NAME)
from inverse_dynamics.urdf import parameters_from_urdf
import yaml

PROGRAM = 'urdf_to_params'
_PLAIN = re.compile(r'[A-Za-z_][A-Za-z0-9_]*\Z')


def _float_text(value: float) -> str:
    """Return the shortest exact text of a float that YAML 1.1 and rcl both read as a float."""
    text = repr(float(value))
    mantissa, _, exponent = text.partition('e')
    if exponent and '.' not in mantissa:
        text = f'{mantissa}.0e{exponent}'  # PyYAML reads 1e-05 as a string, 1.0e-05 as a float
    return text


def _scalar_text(value) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (int, float)):
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f'not a finite number: {value!r}')
        return _float_text(value)
    text = str(value)
    if _PLAIN.match(text) and yaml.safe_load(text) == text and not _rcl_reads_as_non_string(text):
        return text
    return json.dumps(text)  # a double-quoted YAML scalar


def _rcl_reads_as_non_string(text: str) -> bool:
    """Return whether rcl's parameter parser would read this plain scalar as a bool or number."""
    if text.lower() in ('y', 'n', 'yes', 'no', 'on', 'off', 'true', 'false'):
        return True
    try:
        float(text.replace('.inf', 'inf').replace('.nan', 'nan'))
    except ValueError:
        return False
    return True


def _is_flat(value) -> bool:
    return isinstance(value, dict) and not any(isinstance(item, (dict, list))
                                               for item in value.values())


def _yaml_lines(tree: dict, indent: int):
    pad = ' ' * indent
    for key, value in tree.items():
        name = _scalar_text(key)
        if isinstance(value, list):
            yield f'{pad}{name}: [{", ".join(_scalar_text(item) for item in value)}]'
        elif _is_flat(value) and key == 'inertia':
            items = ', '.join(f'{_scalar_text(k)}: {_scalar_text(v)}' for k, v in value.items())
            yield f'{pad}{name}: {{{items}}}'
        elif isinstance(value, dict):
            yield f'{pad}{name}:'
            yield from _yaml_lines(value, indent + 2)
        else:
            yield f'{pad}{name}: {_scalar_text(value)}'


def format_parameter_file(parameters: dict, comments=(), node_name: str = NODE_NAME) -> str:
    """
    Return a ROS 2 parameter YAML file holding ``parameters`` for one node.

    :param parameters: the nested ``ros__parameters`` content (strings, floats, lists, maps).
    :param comments: lines for the header comment (without ``#``); long lines are wrapped.
    :param node_name: the top-level key.
    :return: the file text; floats are written as the shortest text that reads back exactly.
    """
    lines = []
    for comment in comments:
        wrapped = textwrap.wrap(comment, width=97, break_long_words=False,
                                break_on_hyphens=False, subsequent_indent='    ')
        lines.extend(f'# {line}'.rstrip() for line in wrapped or [''])
    lines.append(f'{_scalar_text(node_name)}:')
    lines.append('  ros__parameters:')
    lines.extend(_yaml_lines(parameters, 4))
    return '\n'.join(lines) + '\n'


def _parse_gravity(text: str):
    parts = text.split(',')
    try:
        values = [float(part) for part in parts]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(value) for value in values):
        raise ConfigError(f'--gravity: expected 3 comma-separated finite numbers x,y,z [m/s^2], '
                          f'got {text!r}')
    return values


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``urdf_to_params``."""
    parser = argparse.ArgumentParser(
        prog=PROGRAM,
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
    return parser


def _join_values(argv):
    """Turn ``--gravity -1,0,0`` into ``--gravity=-1,0,0``, which argparse would refuse."""
    joined, rest = [], list(argv)
    while rest:
        argument = rest.pop(0)
        if argument == '--gravity' and rest:
            argument = f'--gravity={rest.pop(0)}'
        joined.append(argument)
    return joined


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
    args = build_parser().parse_args(_join_values(sys.argv[1:] if argv is None else argv))
    try:
        gravity = _parse_gravity(args.gravity)
        xml, name = _read(args.urdf)
        parameters, notes = parameters_from_urdf(xml, args.base, args.tip, gravity, name)
        model = model_from_parameters(flatten_parameters(parameters), name)
        command = [PROGRAM, name if args.urdf != '-' else '-']
        if args.base:
            command += ['--base', args.base]
        if args.tip:
            command += ['--tip', args.tip]
        command.append('--gravity=' + ','.join(_float_text(value) for value in gravity))
        comments = [
            f'Robot model for the inverse_dynamics node, converted from the URDF {name}.',
            f'Generated by: {" ".join(command)}',
            'Units: m, rad, kg, kg m^2 (inertia about the CoM, in the joint frame), m/s^2 '
            '(gravity, in the base link frame), N m or N (effort_limit).',
            'Conversion notes:',
        ] + [f'  - {note}' for note in notes]
        text = format_parameter_file(parameters, comments)
        if args.output:
            try:
                with open(args.output, 'w', encoding='utf-8') as stream:
                    stream.write(text)
            except OSError as error:
                raise ConfigError(f'{os.path.basename(args.output)}: cannot write: '
                                  f'{error.strerror}') from error
        else:
            sys.stdout.write(text)
    except ConfigError as error:
        print(f'{PROGRAM}: error: {error}', file=sys.stderr)
        return 1
    for warning in model_warnings(model):
        print(f'{PROGRAM}: warning: {warning}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
