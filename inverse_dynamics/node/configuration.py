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
What the node's parameters mean, without ROS: start-up values and validated configurations.

At start-up, :func:`startup_values` decides where the robot comes from (the ``--params-file``
entries that reach the node, or the installed default robot when no file and no ``joints`` are
given) and which model parameters the node declares. Every parameter change then goes through
:func:`configure`, which validates all values as a whole (node options, and the model from the
parameters or from the held ``robot_description``) into one immutable :class:`Configuration`,
which the node installs atomically or refuses.
"""

import array
import copy
from dataclasses import dataclass
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple

from inverse_dynamics.mathematics.model import (
    check_gravity, check_joint_names, check_number, ConfigError, DEFAULT_GRAVITY, INERTIA_KEYS,
    JOINT_KEYS, model_notes, model_warnings, payload_from_parameters, PAYLOAD_KEYS, RobotModel,
    TOP_LEVEL_KEYS, with_collision_thresholds, with_payload)
from inverse_dynamics.node.options import NODE_OPTIONS
from inverse_dynamics.robot_files.params_file import (
    default_parameters_file, is_model_parameter, load_parameters_file, matching_keys,
    model_from_node_parameters, model_parameters, parameters_for_node, read_parameters_file)
from inverse_dynamics.robot_files.urdf import model_from_urdf

_DESCRIPTION_MODE_KEYS = frozenset(['gravity'] + [key.name for key in PAYLOAD_KEYS])
# robot_description mode: <joint>.collision_threshold is a parameter of each URDF joint (a URDF
# has no thresholds); the others of a joint come from the URDF.
THRESHOLD_SUFFIX = '.collision_threshold'
_MODE_INDEPENDENT_KEYS = tuple(key for key in TOP_LEVEL_KEYS + PAYLOAD_KEYS
                               if key.name in _DESCRIPTION_MODE_KEYS)
MEASURED_ACCELERATION_WARNING = (
    'command_measured_acceleration is true: effort_commands include M(q) qdd with qdd '
    'differentiated from the measured velocities. As a command that is positive feedback on '
    "acceleration: it cancels the arm's inertia, and the loop diverges with a PD around it or "
    'a plant lighter than the model (doc/physics.md). Use it for monitoring on joint_torques, '
    'which include it anyway')
_DESCRIPTIONS = {key.name: key.description for key in TOP_LEVEL_KEYS + JOINT_KEYS + PAYLOAD_KEYS}


def plain(value):
    """Return a parameter value as plain Python (lists, not array.array), as the core expects."""
    if isinstance(value, (array.array, tuple)):
        return list(value)
    return value


def describe_model_parameter(name: str) -> str:
    """
    Return the description of a model parameter for its ROS parameter descriptor.

    :param name: ``joints``, ``gravity`` or ``<joint>.<key>``.
    :return: one sentence with units.
    """
    if name in _DESCRIPTIONS:
        return _DESCRIPTIONS[name]
    joint, _, key = name.partition('.')
    return f'{joint}: {_DESCRIPTIONS.get(key, "Robot model parameter.")}'


@dataclass(frozen=True)
class StartupValues:
    """The parameter values a node starts from, and what it should say about them."""

    values: Dict[str, Any]
    model_names: Tuple[str, ...]
    source: str
    notes: Tuple[str, ...]
    warnings: Tuple[str, ...]


def startup_values(overrides: Mapping[str, Any], parameter_files: Sequence[str],
                   fully_qualified_name: str) -> StartupValues:
    """
    Return the values a node starts from: its overrides, or the default robot under them.

    :param overrides: the values the node was given (``--params-file``, ``-p``,
        ``parameter_overrides``), flat.
    :param parameter_files: the ``--params-file`` arguments of the process.
    :param fully_qualified_name: the node's namespace and name (after remapping).
    :return: the values, the model parameters to declare, the source to name in messages, and
        notes and warnings to log.
    :raises ConfigError: if a parameter file reaches no parameter of this node, or names no
        robot while the default robot would be needed.
    """
    for path in parameter_files:
        if not parameters_for_node(path, fully_qualified_name):
            keys = ', '.join(read_parameters_file(path)) or 'none'
            raise ConfigError(
                f'{path}: no entry applies to node {fully_qualified_name} (top-level keys: '
                f'{keys}); write its parameters under one of: '
                f'{", ".join(matching_keys(fully_qualified_name))}')
    values = {name: plain(value) for name, value in overrides.items()}
    notes, warnings = [], []
    source = ', '.join(parameter_files) or fully_qualified_name
    robot_description = values.get('model_source') == 'robot_description'
    if not robot_description and 'joints' not in values:
        if parameter_files:
            raise ConfigError(
                f'{source}: joints: missing (required, the ordered list of joint names); the '
                'default robot is used only when no --params-file is given')
        path = default_parameters_file()
        values = dict(load_parameters_file(path), **values)
        source = str(path)
        notes.append(f'no --params-file and no joints parameter: using the default robot {path}')
    if robot_description:
        ignored = sorted(name for name in values if is_model_parameter(name)
                         and name not in _DESCRIPTION_MODE_KEYS
                         and not name.endswith(THRESHOLD_SUFFIX))
        if ignored:
            warnings.append(f'model_source is robot_description: ignoring the model parameters '
                            f'{", ".join(ignored)}')
        # Checked against the URDF's joints when it arrives.
        names = {name for name in values if name.endswith(THRESHOLD_SUFFIX)}
    else:
        # Every key of every joint, with its default where the file has none, so that each
        # can be listed and set live.
        joints = check_joint_names(values.get('joints'), f'{source}: joints')
        model_parameters(values, source)  # joint names that collide with node parameters
        for key in TOP_LEVEL_KEYS:
            if key.default is not None:
                values.setdefault(key.name, copy.copy(key.default))
        for joint in joints:
            for key in JOINT_KEYS:
                if key.default is not None:
                    values.setdefault(f'{joint}.{key.name}', copy.copy(key.default))
        names = {name for name in values if is_model_parameter(name)}
    # Gravity and the payload are parameters in either mode (a URDF has neither).
    for key in _MODE_INDEPENDENT_KEYS:
        values.setdefault(key.name, copy.copy(key.default))
        names.add(key.name)
    return StartupValues(values=values, model_names=tuple(sorted(names)), source=source,
                         notes=tuple(notes), warnings=tuple(warnings))


@dataclass(frozen=True)
class Configuration:
    """A validated set of parameters: node options and the model (None: no model yet)."""

    options: Mapping[str, Any]
    model: Optional[RobotModel]


def check_options(values: Mapping[str, Any], source: str) -> Dict[str, Any]:
    """
    Return every node option of ``values`` checked and typed (defaults for the missing ones).

    :param values: flat parameter values.
    :param source: what to name in messages.
    :return: option name -> value.
    :raises ConfigError: naming the source and the option.
    """
    options = {}
    for option in NODE_OPTIONS:
        try:
            options[option.name] = option.check(values.get(option.name, option.default))
        except ValueError as error:
            raise ConfigError(f'{source}: {error}') from error
    return options


def configure(values: Mapping[str, Any], model_names: Sequence[str], source: str,
              description: Optional[str] = None) -> Configuration:
    """
    Return the validated configuration of a node's parameter values.

    :param values: every parameter value (options and model), flat.
    :param model_names: the model parameters the node has.
    :param source: what to name in messages (a file, or the node).
    :param description: the URDF to convert in ``robot_description`` mode (None: none yet).
    :return: a :class:`Configuration`.
    :raises ConfigError: naming the source and the parameter.
    """
    options = check_options(values, source)
    if options['model_source'] == 'parameters':
        model = model_from_node_parameters(
            {name: values[name] for name in model_names if name in values}, source)
        check_wrench_frame(model, options['wrench_frame'], source)
        return Configuration(options=options, model=model)
    gravity = check_gravity(values.get('gravity', list(DEFAULT_GRAVITY)), f'{source}: gravity')
    model = None
    if description is not None:
        model = model_from_urdf(description, options['base_link'] or None,
                                options['tip_link'] or None, gravity=gravity,
                                source='robot_description')
        model = with_payload(model, payload_from_parameters(model, values, source))
        model = with_description_thresholds(model, values, source)
        check_wrench_frame(model, options['wrench_frame'], source)
    return Configuration(options=options, model=model)


def threshold_names(model: RobotModel) -> Tuple[str, ...]:
    """Return the ``<joint>.collision_threshold`` parameter names of a model's joints."""
    return tuple(f'{joint}{THRESHOLD_SUFFIX}' for joint in model.joint_names)


def with_description_thresholds(model: RobotModel, values: Mapping[str, Any],
                                source: str) -> RobotModel:
    """
    Return a URDF's model with the thresholds of its ``<joint>.collision_threshold`` values.

    A joint without one gets 0 (it does not trigger). A non-zero threshold for a joint the URDF
    does not have is an error (a misspelt joint would otherwise go unwatched); a zero one is
    ignored (the node declares one per joint of each URDF it receives, and a new URDF may have
    other joints).

    :param model: converted from ``robot_description``.
    :param values: the node's parameter values, flat.
    :param source: what to name in messages.
    :return: a new model (the rest unchanged).
    :raises ConfigError: naming the parameter.
    """
    given = {name[:-len(THRESHOLD_SUFFIX)]: value for name, value in values.items()
             if name.endswith(THRESHOLD_SUFFIX)}
    thresholds = [check_number(given.pop(joint, 0.0), f'{source}: {joint}{THRESHOLD_SUFFIX}',
                               minimum=0.0) for joint in model.joint_names]
    stray = sorted(name for name, value in given.items() if value != 0.0)
    if stray:
        raise ConfigError(f'{source}: {stray[0]}{THRESHOLD_SUFFIX}: robot_description has no '
                          f'joint {stray[0]!r} (its joints: {", ".join(model.joint_names)})')
    return with_collision_thresholds(model, thresholds)


def check_wrench_frame(model: RobotModel, frame: str, source: str) -> str:
    """
    Return the frame ``wrench_frame`` names (empty: the last joint's), or raise ConfigError.

    :param model: the model in use.
    :param frame: the option's value.
    :param source: what to name in messages.
    :return: the frame's name.
    """
    name = frame or model.joint_names[-1]
    found = model.frames.get(name)
    if found is None or found.joint < 0:
        moving = [key for key, value in model.frames.items() if value.joint >= 0]
        raise ConfigError(f'{source}: wrench_frame: {name!r} is not a frame fixed to a link '
                          f'that moves (one of {", ".join(moving)})')
    return name


def payload_parameters(message) -> Dict[str, Any]:
    """
    Return the ``payload.*`` parameter values of a ``geometry_msgs/InertiaStamped``.

    :param message: the message (or any object with its fields): ``inertia.m`` [kg],
        ``inertia.com`` [m] and ``inertia.ixx`` .. ``izz`` [kg m^2] about the centre of mass,
        in the frame ``header.frame_id`` (empty: the last joint).
    :return: parameter name -> value, for one atomic parameter change.
    """
    inertia = message.inertia
    values = {'payload.mass': float(inertia.m),
              'payload.com': [float(inertia.com.x), float(inertia.com.y), float(inertia.com.z)],
              'payload.joint': str(message.header.frame_id)}
    for key in INERTIA_KEYS:
        values[f'payload.inertia.{key}'] = float(getattr(inertia, key))
    return values


def changed_configuration(values: Mapping[str, Any], changes, model_names: Sequence[str],
                          source: str, description: Optional[str] = None):
    """
    Return the configuration after a parameter change, or why the change is refused.

    :param values: every parameter value now (options and model), flat.
    :param changes: (name, value) pairs; a value of None deletes the parameter, which is
        refused. Names that are not the node's own (ROS's ``use_sim_time``) are ignored.
    :param model_names: the model parameters the node has.
    :param source: what to name in messages.
    :param description: the URDF in use in ``robot_description`` mode.
    :return: ``(configuration, None)``, ``(None, reason)``, or ``(None, None)`` when no change
        concerns the node.
    """
    values = dict(values)
    ours = [(name, value) for name, value in changes if name in values]
    if not ours:
        return None, None
    for name, value in ours:
        if value is None:
            return None, f'{name}: cannot be deleted'
        values[name] = plain(value)
    try:
        return configure(values, model_names, source, description), None
    except ValueError as error:  # ConfigError, or an option's ValueError
        return None, str(error)
    except Exception as error:  # a value nobody foresaw must not take the node down
        return None, f'{type(error).__name__}: {error}'


def change_notes(old: Optional[Configuration], new: Configuration, logged: set):
    """
    Return what to log when ``new`` replaces ``old``: (information, warnings).

    :param old: the configuration in use (None at start-up).
    :param new: the one that replaces it.
    :param logged: model warnings logged before (updated): each is logged once.
    :return: two lists of lines.
    """
    information, warnings = [], []
    model = new.model
    if model is not None:
        for warning in model_warnings(model):
            if warning not in logged:
                logged.add(warning)
                warnings.append(warning)
        for note in model_notes(model):
            if note not in logged:
                logged.add(note)
                information.append(note)
        if old is None or old.model is None or old.model.joint_names != model.joint_names:
            information.append(f'model from {model.source}: {model.dof} joints '
                               f'({", ".join(model.joint_names)})')
    options = new.options
    if (options['command_measured_acceleration'] and options['include_inertia']
            and options['acceleration_source'] == 'differentiate'
            and MEASURED_ACCELERATION_WARNING not in logged):
        logged.add(MEASURED_ACCELERATION_WARNING)
        warnings.append(MEASURED_ACCELERATION_WARNING)
    if old is not None and old.options['enabled'] != new.options['enabled']:
        information.append('effort output ' + ('enabled' if new.options['enabled'] else
                                               'disabled (enabled is false)'))
    return information, warnings
