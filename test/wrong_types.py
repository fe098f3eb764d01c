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
The table of wrong types: every key a robot file accepts, and the values each kind refuses.

BASE is a valid planar two-link robot that uses every model key (armature, friction, a
payload), so that each key exists to be spoiled. KEYS gives each key its kind; WRONG lists, per
kind, values of another type (each scalar type where a list is due and the reverse, a map where
a number is due, strings, booleans, null, NaN, huge, empty). FILE_CASES is their product for a
file; LIVE_CASES the part that a live parameter change can carry (no maps, no mixed or nested
lists; None deletes). :func:`expected_message` is what every refusal must look like: one line
that names the key and says what it must be.
"""

import copy
import math
import re

from inverse_dynamics.mathematics.model import INERTIA_KEYS
from inverse_dynamics.node.options import NODE_OPTIONS
import yaml

NAN, INF = math.nan, math.inf
# Written into the file as the text 1.0e+400, a number beyond float64 (YAML reads it as inf).
BEYOND = object()

BASE = {
    'joints': ['shoulder', 'elbow'],
    'gravity': [0.0, -9.81, 0.0],
    'shoulder': {
        'type': 'revolute', 'axis': [0.0, 0.0, 1.0], 'origin_xyz': [0.0, 0.0, 0.0],
        'origin_rpy': [0.0, 0.0, 0.0], 'mass': 2.0, 'com': [0.5, 0.0, 0.0],
        'inertia': {'ixx': 0.001, 'ixy': 0.0, 'ixz': 0.0, 'iyy': 0.17, 'iyz': 0.0, 'izz': 0.17},
        'armature': 0.01, 'effort_limit': 60.0,
        'friction': {'viscous': 0.1, 'coulomb': 0.2, 'smoothing_velocity': 0.01},
    },
    'elbow': {
        'type': 'revolute', 'axis': [0.0, 0.0, 1.0], 'origin_xyz': [1.0, 0.0, 0.0],
        'mass': 1.5, 'com': [0.4, 0.0, 0.0], 'inertia': {'ixx': 0.001, 'iyy': 0.08, 'izz': 0.08},
    },
    'payload': {'mass': 0.5, 'com': [0.1, 0.0, 0.0], 'joint': 'elbow',
                'inertia': {'ixx': 0.001, 'iyy': 0.001, 'izz': 0.001}},
}

NUMBER, LIMITLESS, VECTOR, JOINTS, JOINT_TYPE, FRAME, MAP = (
    'number', 'limitless number', 'vector', 'joints', 'joint type', 'frame', 'map')
OPTION_FLOAT, OPTION_BOOL, OPTION_CHOICE, OPTION_STRING = (
    'option float', 'option bool', 'option choice', 'option string')
MODEL_BOOL, ROS_BOOL, QOS_COUNT, QOS_NAME = 'model bool', 'ros bool', 'qos count', 'qos name'

_SCALARS_FOR_A_LIST = [('integer', 6), ('negative', -1), ('float', 6.5), ('true', True),
                       ('string', 'abc'), ('nan', NAN), ('huge', 1e308), ('beyond', BEYOND)]
_NOTHING = [('null', None), ('empty map', {}), ('map', {'x': 1.0}), ('empty list', [])]
WRONG = {
    NUMBER: [('true', True), ('string', 'abc'), ('numeric string', '1.5'), ('nan', NAN),
             ('infinity', INF), ('huge', 1e308), ('beyond', BEYOND), *_NOTHING,
             ('list', [1.0, 2.0, 3.0]), ('string list', ['a'])],
    LIMITLESS: [('true', True), ('string', 'abc'), ('nan', NAN), *_NOTHING,
                ('list', [1.0, 2.0]), ('string list', ['a'])],
    VECTOR: [*_SCALARS_FOR_A_LIST, *_NOTHING, ('short list', [1.0, 2.0]),
             ('long list', [1.0, 2.0, 3.0, 4.0]), ('string list', ['a', 'b', 'c']),
             ('bool list', [True, False, True]), ('nan list', [NAN] * 3),
             ('huge list', [1e308] * 3), ('beyond list', [BEYOND] * 3),
             ('nested list', [[1.0], [2.0], [3.0]]), ('mixed list', [1, 2.0, 3]),
             ('list of maps', [{'x': 1.0}])],
    JOINTS: [*_SCALARS_FOR_A_LIST, ('joint name', 'shoulder'), ('null', None),
             ('empty map', {}), ('map', {'shoulder': 1.0}), ('empty list', []),
             ('number list', [1.0, 2.0]), ('bool list', [True, False]),
             ('nested list', [['shoulder'], ['elbow']]), ('list of maps', [{'x': 1.0}])],
    JOINT_TYPE: [('integer', 6), ('true', True), ('nan', NAN), ('string', 'rotary'),
                 *_NOTHING, ('list', ['revolute'])],
    FRAME: [('integer', 6), ('true', True), ('nan', NAN), ('string', 'nowhere'), *_NOTHING,
            ('list', ['elbow'])],
    MAP: [('integer', 6), ('true', True), ('nan', NAN), ('string', 'abc'), ('null', None),
          ('empty map', {}), ('empty list', []), ('list', [1.0, 2.0, 3.0])],
    OPTION_FLOAT: [('true', True), ('string', 'abc'), ('nan', NAN), ('infinity', INF),
                   *_NOTHING, ('list', [1.0])],
    OPTION_BOOL: [('integer', 1), ('float', 1.0), ('string', 'abc'), ('quoted true', 'true'),
                  *_NOTHING, ('list', [True])],
    OPTION_CHOICE: [('integer', 6), ('true', True), ('nan', NAN), ('string', 'abc'), *_NOTHING,
                    ('list', ['zero'])],
    OPTION_STRING: [('integer', 6), ('true', True), ('nan', NAN), *_NOTHING, ('list', ['a'])],
    ROS_BOOL: [('integer', 6), ('float', 1.0), ('string', 'abc'), *_NOTHING, ('list', [True])],
    MODEL_BOOL: [('integer', 1), ('float', 1.0), ('string', 'abc'), ('quoted true', 'true'),
                 *_NOTHING, ('list', [True])],
    QOS_COUNT: [('string', 'abc'), ('negative', -5), ('float', 1.5), ('true', True),
                ('null', None), ('list', [10])],
    QOS_NAME: [('integer', 6), ('string', 'sometimes'), ('true', True), ('null', None),
               ('list', ['reliable'])],
}


def _option_kind(option) -> str:
    if isinstance(option.default, bool):
        return OPTION_BOOL
    if isinstance(option.default, float):
        return OPTION_FLOAT
    return OPTION_CHOICE if option.choices else OPTION_STRING


_JOINT_KEYS = [('type', JOINT_TYPE), ('axis', VECTOR), ('origin_xyz', VECTOR),
               ('origin_rpy', VECTOR), ('mass', NUMBER), ('com', VECTOR), ('inertia', MAP),
               *((f'inertia.{key}', NUMBER) for key in INERTIA_KEYS), ('armature', NUMBER),
               ('effort_limit', LIMITLESS), ('friction', MAP), ('friction.viscous', NUMBER),
               ('friction.coulomb', NUMBER), ('friction.smoothing_velocity', NUMBER)]
QOS = 'qos_overrides./joint_states.subscription'
KEYS = [
    ('joints', JOINTS), ('gravity', VECTOR), ('planar_inertias', MODEL_BOOL), ('shoulder', MAP),
    *((f'shoulder.{key}', kind) for key, kind in _JOINT_KEYS),
    ('elbow.mass', NUMBER), ('elbow.origin_xyz', VECTOR),
    ('payload', MAP), ('payload.mass', NUMBER), ('payload.com', VECTOR),
    ('payload.joint', FRAME), ('payload.inertia', MAP),
    *((f'payload.inertia.{key}', NUMBER) for key in INERTIA_KEYS),
    *((option.name, _option_kind(option)) for option in NODE_OPTIONS),
    ('use_sim_time', ROS_BOOL), ('start_type_description_service', ROS_BOOL),
    (f'{QOS}.depth', QOS_COUNT), (f'{QOS}.reliability', QOS_NAME),
    (f'{QOS}.history', QOS_NAME),
]
KIND = dict(KEYS)
FILE_CASES = [(key, label, value) for key, kind in KEYS for label, value in WRONG[kind]]
# What a live change cannot carry: maps and the parameters that are not declared as such.
_LIVE_KINDS = (NUMBER, LIMITLESS, VECTOR, JOINT_TYPE, FRAME, MODEL_BOOL, OPTION_FLOAT,
               OPTION_BOOL, OPTION_CHOICE, OPTION_STRING)


def _representable(value) -> bool:
    if isinstance(value, dict) or value is BEYOND:
        return False
    if isinstance(value, list):
        return (not value or (len({type(item) for item in value}) == 1
                              and not isinstance(value[0], (list, dict)) and BEYOND not in value))
    return True


LIVE_CASES = [(key, label, value) for key, kind in KEYS if kind in _LIVE_KINDS
              for label, value in WRONG[kind]
              if _representable(value) and label != 'null'] + [
    (key, 'deleted', None) for key, kind in KEYS if kind in _LIVE_KINDS] + [
    ('joints', 'integer', 6), ('joints', 'string list', ['a'])]


def case_ids(cases):
    """Return the test ids of cases: ``<key>=<label>``."""
    return [f'{key}={label}' for key, label, _ in cases]


def spoiled(key: str, value):
    """Return a deep copy of BASE (as ros__parameters) with ``key`` set to ``value``."""
    tree = copy.deepcopy(BASE)
    parts = key.split('.')
    node = tree
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value
    return tree


def robot_file(path, key: str, value):
    """Write BASE with ``key`` set to ``value`` as a parameter file at ``path``; return it."""
    text = yaml.safe_dump({'/**': {'ros__parameters': spoiled(key, _marked(value))}})
    path.write_text(text.replace("'<beyond>'", '1.0e+400'))
    return path


def _marked(value):
    if value is BEYOND:
        return '<beyond>'
    if isinstance(value, list):
        return [_marked(item) for item in value]
    return value


def flat_base():
    """Return BASE as flat parameters (dotted names), as a node's overrides."""
    from inverse_dynamics.mathematics.model import flatten_parameters

    return flatten_parameters(BASE)


# After the key: what it must be (or, for a key that is not one, what is known instead).
_EXPECTED = re.compile(r'((joint names )?must |mixes |missing \(required|unknown parameter; '
                       r"|'[^']*' is not a joint or link of the chain)")


def expected_message(message: str, source: str, key: str) -> bool:
    """
    Return whether a refusal is one line that names ``key`` and says what is expected.

    :param message: the error text.
    :param source: what it must start with (the file, or the node's name).
    :param key: the key that was spoiled; a map in its place may name a key below it.
    :return: true if the message is as it must be.
    """
    head = f'{source}: {key}'
    if '\n' in message or not message.startswith(head):
        return False
    rest = message[len(head):]
    if rest.startswith('.'):  # a key inside a map put where a value was due
        rest = rest[rest.index(':'):] if ':' in rest else rest
    return rest.startswith(': ') and _EXPECTED.match(rest[2:]) is not None
