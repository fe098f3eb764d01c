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
The ROS 2 parameter file: reading, node-key matching, the model's share of it, writing.

A parameter file maps node names to ``ros__parameters`` (rcl_yaml_param_parser; a key may
also be a namespace holding node names). rcl matches a key against a node's fully qualified
name after putting a ``/`` in front of it, where ``/*`` stands for one name token and ``/**``
for any number of them (rclpy's ``_populate_node_parameters_from_rcl_params``). One file holds
the robot model (:mod:`inverse_dynamics.mathematics.model`), the node's options
(:mod:`inverse_dynamics.node.options`) and ROS's own parameters; this module tells them apart, so
that the node, the command-line tools and :func:`load_model` read one file the same way.
:func:`format_parameter_file` makes the text of a file that these read back exactly (the tools
write it with :func:`inverse_dynamics.offline.outputs.write_text_file`).
Never imports ROS: rcl reads the file for the node, this module for everyone else, and checks
it before rcl does so that mistakes get a message that says what to do.
"""

import json
import math
import os
from pathlib import Path
import re
import sys
import textwrap
from typing import Any, Dict, Iterable, List, Mapping, Tuple

from inverse_dynamics.mathematics.model import (
    check_joint_names, check_not_below, ConfigError, flatten_parameters, model_from_parameters,
    RESERVED_NAMES, RobotModel)
from inverse_dynamics.node.options import NODE_OPTION_NAMES, NODE_OPTIONS
import yaml

NODE_NAME = 'inverse_dynamics'
PACKAGE_NAME = 'inverse_dynamics'
DEFAULT_ROBOT_FILE = 'seed_robot.yaml'
# The key of the files this package writes: every node in any namespace, under any name
# (``-r __ns:=/left_arm``, ``-r __node:=left_id``), reads them unchanged.
WRITTEN_NODE_KEY = '/**'
# Parameters that every ROS 2 node has or that rclpy adds; they are not part of the model.
ROS_PARAMETER_NAMES = frozenset({'use_sim_time', 'start_type_description_service'})
ROS_PARAMETER_PREFIXES = ('qos_overrides.',)
# Joint names that would collide with a node parameter in the same ``ros__parameters`` map.
NODE_RESERVED_NAMES = (RESERVED_NAMES | NODE_OPTION_NAMES | ROS_PARAMETER_NAMES
                       | {prefix.rstrip('.') for prefix in ROS_PARAMETER_PREFIXES})
_TOKEN = re.compile(r'[A-Za-z_][A-Za-z0-9_]*\Z')
_OTHER_NAMES = NODE_OPTION_NAMES | ROS_PARAMETER_NAMES  # the single values besides the model

# --- Plain scalars as rcl types them (rcl_yaml_param_parser's get_value) --------------------
# rcl reads a plain (unquoted) scalar as a bool if it is one of these words, else as an integer
# if C's strtol (base 0: 0x hex, 0 octal) takes all of it without overflow, else as a double if
# strtod takes all of it without overflow or underflow (or it is one of YAML's .inf and .nan
# spellings), else as a string; it ignores tags, and a key is always a string. PyYAML's YAML 1.1
# rules differ: 1e-05 and 1e5 are strings there, 1_000 and 1:30 integers, 2001-12-14 a date.
_RCL_TRUE = frozenset('Y y yes Yes YES true True TRUE on On ON'.split())
_RCL_FALSE = frozenset('N n no No NO false False FALSE off Off OFF'.split())
_RCL_INTEGER = re.compile(r'[+-]?(?:0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)\Z')
_RCL_YAML_SPECIALS = {f'{sign}.{word}': value for sign, factor in (('', 1.0), ('+', 1.0),
                                                                   ('-', -1.0))
                      for word, value in (('inf', factor * math.inf), ('Inf', factor * math.inf),
                                          ('INF', factor * math.inf))}
_RCL_YAML_SPECIALS.update({'.nan': math.nan, '.NaN': math.nan, '.NAN': math.nan})
_RCL_DECIMAL = re.compile(r'[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z')
_RCL_HEXADECIMAL = re.compile(
    r'[+-]?0[xX](?:[0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)(?:[pP][+-]?[0-9]+)?\Z')
_RCL_WORD = re.compile(r'[+-]?(?:inf|infinity|nan(?:\([0-9A-Za-z_]*\))?)\Z', re.IGNORECASE)
_INT64 = 2 ** 63


def rcl_scalar(text: str):
    """
    Return a plain YAML scalar as rcl's parameter parser types it: bool, int, float or str.

    :param text: the scalar as written (not quoted).
    :return: the value.
    """
    if text in _RCL_TRUE or text in _RCL_FALSE:
        return text in _RCL_TRUE
    if _RCL_INTEGER.match(text):
        value = int(text, 0) if not re.match(r'[+-]?0[0-7]', text) else int(text, 8)
        if -_INT64 <= value < _INT64:  # strtol's range, else ERANGE and on to strtod
            return value
    if text in _RCL_YAML_SPECIALS:
        return _RCL_YAML_SPECIALS[text]
    if _RCL_WORD.match(text):
        return float(text.split('(')[0].replace('infinity', 'inf').replace('INFINITY', 'inf'))
    if _RCL_DECIMAL.match(text):
        value = float(text)
    elif _RCL_HEXADECIMAL.match(text):
        sign = -1.0 if text.startswith('-') else 1.0
        digits = text.lstrip('+-')
        value = sign * float.fromhex(digits if 'p' in digits.lower() else digits + 'p0')
    else:
        return text
    mantissa = re.sub(r'[eEpP].*', '', text.lstrip('+-')).lower().replace('0x', '')
    nonzero = any(character not in '0.' for character in mantissa)
    if math.isinf(value) or (nonzero and abs(value) < sys.float_info.min):
        return text  # strtod's ERANGE (overflow, or underflow to a subnormal or zero)
    return value


class _RclLoader(yaml.SafeLoader):
    """PyYAML's safe loader with rcl's typing of plain values and string keys."""

    def construct_mapping(self, node, deep=False):
        for key_node, _ in node.value:
            if isinstance(key_node, yaml.ScalarNode):
                key_node.tag = 'tag:yaml.org,2002:str'
        return super().construct_mapping(node, deep)


def _construct_rcl_scalar(loader, node):
    return rcl_scalar(loader.construct_scalar(node))


_RCL_TAG = '!inverse_dynamics/rcl-scalar'
_RclLoader.add_constructor(_RCL_TAG, _construct_rcl_scalar)
# Every plain scalar but the null spellings (kept as null, so that an empty value is refused
# with its own message) goes to rcl's typing; PyYAML's implicit bool, int, float and timestamp
# resolvers are replaced.
_RclLoader.yaml_implicit_resolvers = {}
_RclLoader.add_implicit_resolver('tag:yaml.org,2002:null', re.compile(r'(?:~|null|Null|NULL|)\Z'),
                                 ['~', 'n', 'N', ''])
_RclLoader.add_implicit_resolver('tag:yaml.org,2002:merge', re.compile(r'<<\Z'), ['<'])
_RclLoader.add_implicit_resolver(_RCL_TAG, re.compile(r'.+\Z', re.DOTALL), None)


def load_yaml(text: str):
    """
    Parse YAML text as rcl reads a parameter file: plain values typed as rcl types them.

    :param text: the document.
    :return: its content (maps with string keys, lists, bool, int, float, str, None for an
        empty or null value).
    :raises yaml.YAMLError: if the text is not YAML.
    """
    return yaml.load(text, Loader=_RclLoader)


# Node keys ------------------------------------------------------------------------------------


def _normalized(key: str) -> str:
    return key if key.startswith('/') else '/' + key


def key_matches_node(key: str, fully_qualified_name: str) -> bool:
    """
    Return whether rcl applies a parameter-file key to the node of that name.

    :param key: a top-level key of the file (``inverse_dynamics``, ``/**``, ``/arm/*``, ...).
    :param fully_qualified_name: the node's namespace and name (``/left_arm/inverse_dynamics``).
    :return: true if the key's entry reaches the node.
    """
    pattern = re.escape(_normalized(key)).replace(r'/\*\*', r'(/\w+)*').replace(r'/\*', r'(/\w+)')
    return re.fullmatch(pattern, fully_qualified_name) is not None


def key_names_node(key: str, node_name: str = NODE_NAME) -> bool:
    """
    Return whether a key addresses a node called ``node_name`` in some namespace (the tools' view).

    :param key: a top-level key of the file.
    :param node_name: the node's name without namespace.
    :return: true for ``/**``, ``/**/<node_name>``, ``<node_name>``, ``/<ns>/<node_name>``,
        ``/<ns>/*``, ...
    """
    last = _normalized(key).rsplit('/', 1)[-1]
    return last in ('*', '**', node_name)


def matching_keys(fully_qualified_name: str) -> List[str]:
    """
    Return the usual parameter-file keys that reach a node, for messages that say what to write.

    :param fully_qualified_name: the node's namespace and name.
    :return: keys, the most general first.
    """
    namespace, _, name = fully_qualified_name.rpartition('/')
    keys = ['/**', f'/**/{name}', fully_qualified_name]
    if not namespace:
        keys.append(name)
    return keys


# Reading --------------------------------------------------------------------------------------


def _node_entries(document: Mapping, name: str, prefix: str = '') -> Iterable[Tuple[str, dict]]:
    """Yield (node key, ros__parameters) of a parameter file, namespaces joined in file order."""
    for key, entry in document.items():
        node_key = f'{prefix}/{key}' if prefix else str(key)
        if isinstance(entry, dict) and 'ros__parameters' in entry:
            if set(entry) != {'ros__parameters'}:
                raise ConfigError(f'{name}: {node_key}: must hold exactly one key, '
                                  f'ros__parameters, got {", ".join(map(str, entry))}')
            parameters = entry['ros__parameters']
            if not isinstance(parameters, dict):
                raise ConfigError(f'{name}: {node_key}.ros__parameters: must be a map, '
                                  f'got {parameters!r}')
            yield node_key, parameters
        elif isinstance(entry, dict) and entry and all(isinstance(item, dict)
                                                       for item in entry.values()):
            yield from _node_entries(entry, name, node_key)  # a namespace of node names
        else:
            raise ConfigError(f'{name}: {node_key}: must hold exactly one key, ros__parameters '
                              f'(or, as a namespace, node names), got {entry!r}')


_KINDS = {bool: 'booleans', int: 'integers', float: 'floats', str: 'strings'}
# The QoS policies rclpy reads from ``qos_overrides.<topic>.<publisher|subscription>.<policy>``
# (rclpy.qos_overriding_options): enumerations by name (any case), the depth and the
# durations [ns] as integers >= 0 (a negative depth fails deep in rcl).
_QOS_NAMES = {
    'history': ('keep_last', 'keep_all', 'system_default'),
    'reliability': ('reliable', 'best_effort', 'system_default', 'best_available'),
    'durability': ('volatile', 'transient_local', 'system_default', 'best_available'),
    'liveliness': ('automatic', 'manual_by_topic', 'system_default', 'best_available'),
}
_QOS_COUNTS = {'depth': 'the queue depth', 'deadline': 'a duration [ns]',
               'lifespan': 'a duration [ns]', 'liveliness_lease_duration': 'a duration [ns]'}
# ROS's own parameters that every node declares as booleans: another type is an exception in
# rclpy's Node constructor.
_ROS_BOOLEANS = ('use_sim_time', 'start_type_description_service')


def _value_problem(value) -> str:
    """Return why rcl cannot hold ``value`` as one parameter (empty if it can)."""
    if value is None:
        return ('must be a value, got null (rcl would read the string "null"); give one or '
                'remove the key')
    if isinstance(value, dict):  # only an empty one is left after flattening
        return ('must be a value, got an empty map {} (rcl would misread the keys after it); '
                'give one or remove the key')
    if not isinstance(value, list):
        return ''
    if not value:
        return ('must be a list of values, got [] (rcl would read no value); give them or '
                'remove the key')
    kinds = {type(item) for item in value}
    if not kinds <= set(_KINDS):
        return ('must be a value or a list of numbers, strings or booleans (a ROS 2 parameter '
                f'holds no nested lists, maps or nulls), got {value!r}')
    if kinds == {int, float}:
        return ('mixes integers and floats, which a ROS 2 parameter cannot hold; write every '
                f'element as a float (e.g. 0.0), got {value!r}')
    if len(kinds) > 1:
        mixed = ' and '.join(sorted(_KINDS[kind] for kind in kinds))
        return f'mixes {mixed}, which a ROS 2 parameter cannot hold, got {value!r}'
    return ''


def _ros_parameter_problem(name: str, value) -> str:
    """Return why rclpy would refuse ``value`` for one of ROS's own parameters (or '')."""
    if name in _ROS_BOOLEANS:
        return '' if isinstance(value, bool) else f'must be true or false, got {value!r}'
    if not name.startswith(ROS_PARAMETER_PREFIXES):
        return ''
    policy = name.rsplit('.', 1)[-1]
    if policy in _QOS_NAMES:
        names = _QOS_NAMES[policy]
        if isinstance(value, str) and value.lower() in names:
            return ''
        return f'must be one of {", ".join(names)}, got {value!r}'
    if policy in _QOS_COUNTS:
        if isinstance(value, int) and not isinstance(value, bool) and value >= 0:
            return ''
        return f'must be an integer >= 0 ({_QOS_COUNTS[policy]}), got {value!r}'
    return ''


def _check_values(parameters: Mapping[str, Any], name: str) -> Dict[str, Any]:
    """Return the flat parameters of one node entry, or raise for a value rcl cannot hold."""
    flat = flatten_parameters(parameters, keep_empty=True)
    for key, value in flat.items():
        problem = _value_problem(value) or _ros_parameter_problem(key, value)
        if problem:
            raise ConfigError(f'{name}: {key}: {problem}')
    return flat


def read_parameters_file(path) -> Dict[str, Dict[str, Any]]:
    """
    Read a ROS 2 parameter file, checking what rcl would refuse with a less helpful message.

    :param path: the file.
    :return: node key -> flat parameters (dotted names), in file order; a key that appears
        twice (directly and through a namespace) has its entries merged, later ones winning.
    :raises ConfigError: naming the file: missing or unreadable, not YAML, a URDF, not a map of
        node names to ``ros__parameters``, a value rcl cannot hold (null, an empty map or
        list, a list of lists or maps, an array that mixes types), or a wrong type for one of
        ROS's own parameters (``use_sim_time``, ``qos_overrides.*``), which rclpy would
        raise for in the node's constructor.
    """
    name = os.fspath(path)
    try:
        text = Path(name).read_text(encoding='utf-8')
    except OSError as error:
        raise ConfigError(f'{name}: cannot read: {error.strerror or error}') from error
    except UnicodeDecodeError as error:
        raise ConfigError(f'{name}: not a text file ({error.reason})') from error
    if text.lstrip().startswith('<'):
        raise ConfigError(
            f'{name}: is XML (a URDF?), not a ROS 2 parameter file: convert it with '
            f'"urdf_to_params {os.path.basename(name)} --output robot.yaml", or run the node '
            'with -p model_source:=robot_description and publish the URDF on robot_description')
    try:
        document = load_yaml(text)
    except yaml.YAMLError as error:
        raise ConfigError(f'{name}: not valid YAML: {error}'.replace('\n', ' ')) from error
    if not isinstance(document, dict):
        raise ConfigError(f'{name}: must be a ROS 2 parameter file (a map of node names to '
                          f'ros__parameters), got {type(document).__name__}')
    entries: Dict[str, Dict[str, Any]] = {}
    for key, parameters in _node_entries(document, name):
        entries.setdefault(key, {}).update(_check_values(parameters, name))
    return entries


def load_parameters_file(path, node_name: str = NODE_NAME) -> Dict[str, Any]:
    """
    Read the flat parameters a node called ``node_name`` takes from a parameter file.

    For the command-line tools, which run no node: entries for ``/**``, ``<node_name>``,
    ``/<namespace>/<node_name>`` and other keys whose last token is the name or a wildcard
    apply, in file order (later ones win); other nodes' entries are skipped.

    :param path: the file.
    :param node_name: the node's name.
    :return: dotted parameter names to values.
    :raises ConfigError: if the file cannot be read or has no entry for the node.
    """
    flat = {}
    found = False
    for key, parameters in read_parameters_file(path).items():
        if key_names_node(key, node_name):
            found = True
            flat.update(parameters)
    if not found:
        raise ConfigError(f'{os.fspath(path)}: no parameters for node {node_name!r} (expected '
                          f'a top-level key such as /** or /**/{node_name} holding '
                          'ros__parameters)')
    return flat


def parameters_for_node(path, fully_qualified_name: str) -> Dict[str, Any]:
    """
    Return the flat parameters that rcl gives the node of that name from a parameter file.

    :param path: the file.
    :param fully_qualified_name: the node's namespace and name.
    :return: dotted names to values, possibly empty.
    """
    flat = {}
    for key, parameters in read_parameters_file(path).items():
        if key_matches_node(key, fully_qualified_name):
            flat.update(parameters)
    return flat


# The model's share ----------------------------------------------------------------------------


def is_model_parameter(name: str) -> bool:
    """Return whether a flat parameter name belongs to the model (not a node option or ROS's)."""
    return not (name in ROS_PARAMETER_NAMES or name in NODE_OPTION_NAMES
                or name.startswith(ROS_PARAMETER_PREFIXES))


def model_parameters(parameters: Mapping[str, Any], source: str = '<parameters>'):
    """
    Return the model's parameters among a node's parameters (node options and ROS's dropped).

    :param parameters: flat or nested parameters, as a node or a parameter file has them.
    :param source: what to call them in error messages.
    :return: a flat dictionary for
        :func:`inverse_dynamics.mathematics.model.model_from_parameters`.
    :raises ConfigError: if ``joints`` is not a list of valid joint names, or one is named like
        a node parameter.
    """
    flat = flatten_parameters(parameters)
    for name in flat:
        check_not_below(name, _OTHER_NAMES, source)
    for name in check_joint_names(flat.get('joints'), f'{source}: joints'):
        if name in NODE_RESERVED_NAMES:
            raise ConfigError(f'{source}: joints: {name!r} is a reserved parameter name')
    return {name: value for name, value in flat.items() if is_model_parameter(name)}


def model_from_node_parameters(parameters: Mapping[str, Any], source: str = '<parameters>'):
    """
    Build the robot model of a node's parameters (its options and ROS's own are skipped).

    :param parameters: flat or nested parameters, as a node or a parameter file has them.
    :param source: what to call them in error messages (usually the file name).
    :return: a :class:`~inverse_dynamics.mathematics.model.RobotModel`.
    :raises ConfigError: naming the source and the parameter.
    """
    return model_from_parameters(model_parameters(parameters, source), source)


def check_node_options(parameters: Mapping[str, Any], source: str = '<parameters>'):
    """
    Check the node options among flat parameters as the node does at start-up.

    :param parameters: flat parameters (options not given are not checked).
    :param source: what to call them in error messages (usually the file name).
    :raises ConfigError: naming the source and the option, with what it must be.
    """
    for option in NODE_OPTIONS:
        if option.name in parameters:
            try:
                option.check(parameters[option.name])
            except ValueError as error:  # ConfigError of check_number, or the option's own
                raise ConfigError(f'{source}: {error}') from error


def load_model(path, node_name: str = NODE_NAME) -> RobotModel:
    """
    Load and validate the robot model of a ROS 2 parameter YAML file.

    The node options in the file are checked too (and then left aside), so that a file the
    node would refuse is refused here with the same message.

    :param path: the file.
    :param node_name: the node whose parameters to read.
    :return: a :class:`~inverse_dynamics.mathematics.model.RobotModel`.
    :raises ConfigError: naming the file and the parameter.
    """
    parameters = load_parameters_file(path, node_name)
    check_node_options(parameters, os.fspath(path))
    return model_from_node_parameters(parameters, source=os.fspath(path))


def default_parameters_file() -> Path:
    """
    Return the installed default robot parameter file, ``config/seed_robot.yaml``.

    Looked up in the ament index (a ROS workspace), then relative to the installed package
    (``<prefix>/lib/pythonX.Y/site-packages/inverse_dynamics`` -> ``<prefix>/share``, the colcon
    and virtual-environment layouts; ``<target>/inverse_dynamics`` -> ``<target>/share`` for
    ``pip install --target``), then in the source tree.

    :return: the path of an existing file.
    :raises ConfigError: if none of the places has it.
    """
    candidates = []
    try:
        from ament_index_python.packages import get_package_share_directory
        candidates.append(Path(get_package_share_directory(PACKAGE_NAME, print_warning=False)))
    except (ImportError, LookupError, OSError, ValueError):
        pass  # no ament index here (plain virtual environment): use the layouts below
    package = Path(__file__).resolve().parents[1]  # .../inverse_dynamics
    if len(package.parents) > 3:
        candidates.append(package.parents[3] / 'share' / PACKAGE_NAME)
    candidates += [package.parent / 'share' / PACKAGE_NAME, package.parent]
    for directory in candidates:
        path = directory / 'config' / DEFAULT_ROBOT_FILE
        if path.is_file():
            return path
    raise ConfigError(f'no joints parameter given and the default robot file '
                      f'config/{DEFAULT_ROBOT_FILE} is not installed (looked in '
                      f'{", ".join(str(directory) for directory in candidates)})')


def parameter_file_arguments(arguments) -> Tuple[str, ...]:
    """
    Return the ``--params-file`` values among the ``--ros-args`` of a command line.

    :param arguments: the command line (``sys.argv``), ROS arguments included.
    :return: the file names, in order.
    """
    files, inside = [], False
    arguments = list(arguments)
    for position, argument in enumerate(arguments):
        if argument == '--ros-args':
            inside = True
        elif argument == '--':
            inside = False
        elif inside and argument == '--params-file' and position + 1 < len(arguments):
            files.append(arguments[position + 1])
    return tuple(files)


# Writing --------------------------------------------------------------------------------------


def float_text(value: float) -> str:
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
        return float_text(value)
    text = str(value)
    if _TOKEN.match(text) and yaml.safe_load(text) == text and load_yaml(text) == text:
        return text
    return json.dumps(text)  # a double-quoted YAML scalar


def _yaml_lines(tree: Mapping, indent: int):
    pad = ' ' * indent
    for key, value in tree.items():
        name = _scalar_text(key)
        if isinstance(value, list):
            yield f'{pad}{name}: [{", ".join(_scalar_text(item) for item in value)}]'
        elif isinstance(value, Mapping) and key == 'inertia':
            items = ', '.join(f'{_scalar_text(k)}: {_scalar_text(v)}' for k, v in value.items())
            yield f'{pad}{name}: {{{items}}}'
        elif isinstance(value, Mapping):
            yield f'{pad}{name}:'
            yield from _yaml_lines(value, indent + 2)
        else:
            yield f'{pad}{name}: {_scalar_text(value)}'


def format_parameter_file(parameters: Mapping, comments=(),
                          node_key: str = WRITTEN_NODE_KEY) -> str:
    """
    Return a ROS 2 parameter YAML file holding ``parameters`` for one node key.

    :param parameters: the nested ``ros__parameters`` content (strings, floats, lists, maps).
    :param comments: lines for the header comment (without ``#``); long lines are wrapped.
    :param node_key: the top-level key (default ``/**``: any node name and namespace).
    :return: the file text; floats are written as the shortest text that reads back exactly,
        every array element as a float (rcl wants homogeneous arrays).
    """
    lines = []
    for comment in comments:
        wrapped = textwrap.wrap(comment, width=97, break_long_words=False,
                                break_on_hyphens=False, subsequent_indent='    ')
        lines.extend(f'# {line}'.rstrip() for line in wrapped or [''])
    lines.append(f'{_scalar_text(node_key)}:')
    lines.append('  ros__parameters:')
    lines.extend(_yaml_lines(parameters, 4))
    return '\n'.join(lines) + '\n'
