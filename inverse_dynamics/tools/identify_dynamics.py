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
Command-line tool: identify a robot's dynamic parameters from recorded motion and efforts.

Usage::

    identify_dynamics --params-file PRIOR.yaml INPUT [--topic /joint_states] [--output OUT.yaml]
                      [--validation INPUT2] [--plot OUT.png] [--identify inertia,friction,armature]
    identify_dynamics --params-file ROBOT.yaml --excite OUT.csv --duration T [--rate HZ]
                      [--limits LOW:HIGH[:VEL],... | --urdf ROBOT.urdf]

INPUT is a CSV file (``time``, ``position.<joint>``, optional ``velocity.<joint>`` and
``acceleration.<joint>``, and ``effort.<joint>``) or a ROS 2 bag of ``sensor_msgs/JointState``
with efforts (:func:`inverse_dynamics.offline.recording.read_recording`); missing rates are derived
by a zero-phase Savitzky-Golay fit. The report (base parameters, the fit, RMS errors before and
after) goes to stdout; the method is :mod:`inverse_dynamics.offline.identification`'s. The
identified robot file also sets each joint's ``collision_threshold`` to ``--collision-sigmas``
times the identified model's RMS effort error on the validation data (its residual sigma), so
that it is ready for the node's collision detection. Never imports ROS; scipy (and matplotlib
for ``--plot``) are imported when needed.
"""

import argparse
import dataclasses
import math
import sys
from xml.etree import ElementTree

from inverse_dynamics.mathematics import dynamics
from inverse_dynamics.mathematics.compilation import (
    compile_kernels, idle_cores, report_compiles)
from inverse_dynamics.mathematics.model import (
    ConfigError, model_from_parameters, model_to_parameters, RobotModel, with_collision_thresholds)
from inverse_dynamics.offline.csv_files import write_csv
from inverse_dynamics.offline.excitation import default_limits, excitation_trajectory
from inverse_dynamics.offline.identification import (
    format_combination, GROUPS, identify, MIN_SAMPLES, parse_groups, regression_data, rms_errors)
from inverse_dynamics.offline.outputs import Outputs, plot_format, write_output, write_text_file
from inverse_dynamics.offline.recording import complete, read_recording
from inverse_dynamics.robot_files.params_file import format_parameter_file, load_model
from inverse_dynamics.tools.cli import ArgumentParser, fail, join_negative_values
import numpy as np

PROGRAM = 'identify_dynamics'
VALIDATION_SHARE = 0.2  # held out at the end of INPUT when no --validation is given
# collision_threshold = this many held-out residual sigmas: a Gaussian residual passes +-5 sigma
# about once in 1.7 million samples (half an hour at 1 kHz), and the observer's r is a low-pass of
# the residual, whose noise it shrinks.
COLLISION_SIGMAS = 5.0
# An identified value this small beside the largest of its kind in the robot is the fit's
# round-off (1e-54 for a planar arm's out-of-plane moments, which no effort determines); the
# robot file says 0.0 for it.
ROUND_OFF = 1e-12
CHANGES_SHOWN = 8


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``identify_dynamics``."""
    parser = ArgumentParser(
        prog=PROGRAM, value_options=('--limits',),
        description='Identify the inertial parameters, friction and armature of a serial arm '
                    'from recorded joint motion and efforts (physically consistent, '
                    'regularized towards the prior robot file), or write an exciting '
                    'trajectory to record them with (--excite).',
        epilog='Units: s, rad, m, N m, N. The output robot file loads like any other.')
    parser.add_argument('input', nargs='?', metavar='INPUT',
                        help='CSV file or ROS 2 bag of joint states with efforts')
    parser.add_argument('--params-file', required=True, metavar='FILE',
                        help='the prior robot file: kinematics (kept) and starting values')
    parser.add_argument('--topic', default='/joint_states',
                        help='JointState topic of a bag (default: /joint_states)')
    parser.add_argument('--output', metavar='OUT.yaml', help='write the identified robot file')
    parser.add_argument('--validation', metavar='INPUT2',
                        help='validate on this recording (default: the last 20 %% of INPUT, '
                        'held out of the fit)')
    parser.add_argument('--plot', metavar='OUT.png',
                        help='plot measured and predicted efforts on the validation data')
    parser.add_argument('--identify', default=','.join(GROUPS), metavar='GROUPS',
                        help='comma-separated groups to identify (default: all): inertia (10 '
                        'parameters per link), friction (viscous, coulomb), armature; the '
                        "others keep the prior's values")
    parser.add_argument('--collision-sigmas', type=float, default=COLLISION_SIGMAS, metavar='N',
                        help="set each joint's collision_threshold in --output to N times the "
                        "identified model's RMS effort error on the validation data (default: "
                        "%(default)g; 0: keep the prior's)")
    parser.add_argument('--excite', metavar='OUT.csv',
                        help='write an excitation trajectory instead of identifying')
    parser.add_argument('--duration', type=float, metavar='T',
                        help='--excite: the trajectory duration [s]')
    parser.add_argument('--rate', type=float, default=100.0, metavar='HZ',
                        help='--excite: samples per second (default: 100)')
    parser.add_argument('--limits', metavar='LIMITS',
                        help='--excite: per joint in model order LOWER:UPPER[:VELOCITY] '
                        '[rad | m, rad/s | m/s], comma-separated (default: +-1 rad and 2 '
                        'rad/s, +-0.1 m and 0.2 m/s)')
    parser.add_argument('--urdf', metavar='FILE',
                        help="--excite: take the limits from this URDF's <limit lower upper "
                        'velocity>')
    return parser


def main(argv=None) -> int:
    """
    Run the tool.

    :param argv: arguments without the program name (default: ``sys.argv[1:]``).
    :return: the exit code: 0 on success, 1 on an error (one line on stderr).
    """
    arguments = sys.argv[1:] if argv is None else argv
    parser = build_parser()
    args = parser.parse_args(join_negative_values(arguments, ('--limits',)))
    report_compiles(lambda line: print(f'{PROGRAM}: {line}', file=sys.stderr, flush=True))
    if args.excite is not None:
        if args.input is not None:
            parser.error('--excite writes a trajectory: give no INPUT with it')
        if args.duration is None:
            parser.error('--excite needs --duration')
    elif args.input is None:
        parser.error('give INPUT (a recording to identify from), or --excite OUT.csv')
    try:
        model = load_model(args.params_file)
        with Outputs() as outputs:  # checked now, written all or none at the end
            if args.excite is not None:
                outputs.add(args.excite, '--excite')
                written = _excite(args, model)
            else:
                if args.plot is not None:
                    plot_format(args.plot)
                for option in ('output', 'plot'):
                    if getattr(args, option) is not None:
                        outputs.add(getattr(args, option), f'--{option}')
                written = _identify(args, model)
            outputs.commit()
    except ConfigError as error:
        return fail(PROGRAM, error)
    for line in written:
        print(line)
    return 0


def _compile(uses):
    # After an install, the first run compiles the kernels it uses (a process per idle core) and
    # says so (the readers' on their first call); later runs load them from the disk cache.
    compile_kernels(uses, processes=idle_cores(2))


# --- Identification -----------------------------------------------------------------------

def _recording(path, model: RobotModel, topic: str):
    """Return (recording with rates, q, qd, qdd, tau) of a recording with efforts."""
    recording = read_recording(path, model.joint_names, topic)
    if recording.effort is None:
        raise ConfigError(f'{path}: no efforts (a CSV needs effort.<joint> columns, a bag '
                          'JointStates with effort): the identification fits them')
    recording = complete(recording)
    arrays = (recording.position, recording.velocity, recording.acceleration,
              recording.effort)
    for kind, values in zip(('position', 'velocity', 'acceleration', 'effort'), arrays):
        bad = np.argwhere(~np.isfinite(values))
        if len(bad):
            row, joint = bad[0]
            raise ConfigError(f'{path}: sample {row + 1} (time {recording.time[row]!r} s): '
                              f'{kind}.{model.joint_names[joint]} must be finite, got '
                              f'{float(values[row, joint])!r}')
    return (recording, *(np.ascontiguousarray(values) for values in arrays))


def _identify(args, model: RobotModel):
    """Fit, print the report and write the outputs; return the lines that say what was written."""
    groups = parse_groups(args.identify)
    free_count = sum(_group_size(model, group) for group in groups)
    recording, q, qd, qdd, tau = _recording(args.input, model, args.topic)
    if args.validation is not None:
        fit = slice(0, recording.samples)
        check, *validation = _recording(args.validation, model, args.topic)
        validation_text = f'{args.validation} ({check.samples} samples)'
    else:
        split = recording.samples - max(1, int(round(VALIDATION_SHARE * recording.samples)))
        fit = slice(0, split)
        validation = [values[split:] for values in (q, qd, qdd, tau)]
        validation_text = (f'the last {recording.samples - split} samples of {args.input} '
                           '(held out of the fit)')
    if not (math.isfinite(args.collision_sigmas) and args.collision_sigmas >= 0.0):
        raise ConfigError(f'--collision-sigmas: must be a finite number >= 0, got '
                          f'{args.collision_sigmas!r}')
    fitted = fit.stop - fit.start
    needed = max(MIN_SAMPLES, math.ceil(2 * free_count / model.dof))
    if fitted < needed:
        raise ConfigError(f'{args.input}: {fitted} samples to fit, too few to identify '
                          f'{free_count} parameters (at least {needed}: two efforts per '
                          'parameter)')
    _compile(['regressor', 'batches'])
    data = regression_data(model, q[fit], qd[fit], qdd[fit], tau[fit])
    result = identify(model, data, groups)
    for warning in result.warnings:
        print(f'{PROGRAM}: warning: {warning}', file=sys.stderr)
    fitting = (q[fit], qd[fit], qdd[fit], tau[fit])
    validation_data = regression_data(model, *validation)
    errors = {
        ('prior', 'fitting data'): rms_errors(model, *fitting),
        ('identified', 'fitting data'): rms_errors(result.model, *fitting),
        ('prior', 'validation'): rms_errors(model, *validation),
        ('identified', 'validation'): rms_errors(result.model, *validation),
        ('least squares', 'validation'): validation_data.rms_errors(result.least_squares),
    }
    if args.collision_sigmas:
        thresholds = args.collision_sigmas * errors[('identified', 'validation')]
        result = dataclasses.replace(result, model=with_collision_thresholds(result.model,
                                                                             thresholds))
    print('\n'.join(_report(args, model, recording, fitted, validation_text, result, errors)),
          flush=True)
    written = []
    if args.output is not None:
        write_text_file(args.output, _robot_file(args, model, recording, fitted,
                                                 validation_text, result, errors))
        written.append(f'wrote {args.output}')
    if args.plot is not None:
        _plot(args.plot, model, result.model, validation, errors)
        written.append(f'wrote {args.plot}')
    return written


def _group_size(model: RobotModel, group: str) -> int:
    return model.dof * {'inertia': 10, 'friction': 2, 'armature': 1}[group]


def _unit(model: RobotModel, name: str) -> str:
    joint, key = name.rsplit('.', 1)
    prismatic = model.joints[model.joint_names.index(joint)].is_prismatic
    if key == 'm':
        return 'kg'
    if key.startswith('mc'):
        return 'kg m'
    if key.startswith('i'):
        return 'kg m^2'
    return {'armature': ('kg m^2', 'kg'), 'viscous': ('N m s/rad', 'N s/m'),
            'coulomb': ('N m', 'N')}[key][prismatic]


def _joint_table(model: RobotModel, rows, title: str):
    width = max(10, *(len(name) + 1 for name in model.joint_names))
    label = max(len(name) for name, _ in rows) + 2
    lines = [f'{title:<{label}}' + ''.join(f'{name:>{width}}' for name in model.joint_names)]
    for name, values in rows:
        lines.append(f'  {name:<{label - 2}}'
                     + ''.join(f'{value:>{width}.4g}' for value in values))
    return lines


def _report(args, model, recording, fitted, validation_text, result, errors):
    base = result.base
    names = base.names
    free = result.free
    lines = [f'{PROGRAM}: prior {args.params_file}, joints {", ".join(model.joint_names)}',
             f'fitting data: {args.input}, {fitted} of {recording.samples} samples '
             f'({recording.time[fitted - 1] - recording.time[0]:.4g} s)']
    lines += [f'  {note}' for note in recording.notes]
    lines += [f'validation data: {validation_text}',
              f'identified: {", ".join(result.groups)} ({int(free.sum())} parameters; the '
              "others keep the prior's values)", '',
              f'Base parameters (Gautier and Khalil 1990): rank {base.rank} of '
              f'{int(free.sum())}, condition number {base.condition_number:.4g}',
              '  (of the stacked regressor with unit-norm columns: its largest over its '
              f'{base.rank}th singular value)']
    alone = [index for index in base.base if base.identifiability(index) == 'alone']
    combined = [terms for terms, index in zip(base.combinations(), base.base)
                if index not in alone]
    lines.append(f'  identifiable on their own ({len(alone)}):')
    lines += _wrapped([f'{names[index]} [{_unit(model, names[index])}]' for index in alone])
    lines.append(f'  identifiable only in these combinations ({len(combined)}):')
    for terms in combined:
        first = next(iter(terms))
        lines.append(f'    {format_combination(terms)}   [{_unit(model, first)}]')
    if base.no_effect:
        lines.append(f'  not identifiable, no effect on these efforts ({len(base.no_effect)}):')
        lines += _wrapped([names[index] for index in base.no_effect])
    lines += ['', f'{"base parameter":<44}{"prior":>12}{"least sq.":>12}{"identified":>12}']
    values = [base.values(pi) for pi in (result.prior_parameters, result.least_squares,
                                         result.parameters)]
    for row, terms in enumerate(base.combinations()):
        text = format_combination(terms)
        if len(text) > 42:
            lines.append(f'  {text}')
            text = ''
        lines.append(f'  {text:<42}' + ''.join(f'{value[row]:>12.5g}' for value in values))
    problem = result.least_squares_problem
    lines += ['', 'unconstrained weighted least squares (the solution nearest the prior): '
              + ('physically consistent' if problem is None else
                 f'NOT physically consistent: {problem}'),
              f'physically consistent fit: {result.solver}']
    lines += [f'  {note}' for note in result.notes]
    lines += _joint_table(model, [('noise estimate s_j', result.noise)],
                          'efforts [N m | N]')
    lines.append('')
    lines += _joint_table(model, [(f'{who}, {where}', value)
                                  for (who, where), value in errors.items()],
                          'RMS effort error [N m | N]')
    if args.collision_sigmas:
        lines.append('')
        rows = [(f'{args.collision_sigmas:g} x RMS residual',
                 result.model.collision_thresholds)]
        lines += _joint_table(model, rows, 'collision_threshold [N m | N]')
    lines += ['', "largest changes (in units of the prior term's scale sigma_i):"]
    change = np.abs(result.parameters - result.prior_parameters) / result.scales
    order = [index for index in np.argsort(-change) if free[index] and change[index] > 0]
    for index in order[:CHANGES_SHOWN]:
        before, after = result.prior_parameters[index], result.parameters[index]
        relative = f'{100 * (after - before) / abs(before):+.3g} %' if before else 'from 0'
        lines.append(f'  {names[index]:<22}{before:>12.5g} -> {after:<12.5g} '
                     f'{_unit(model, names[index]):<10} ({relative}; '
                     f'{base.identifiability(index)})')
    return lines


def _wrapped(items, indent='    ', width=99):
    lines, line = [], indent
    for item in items:
        text = item + ', '
        if len(line) + len(text) > width and line.strip():
            lines.append(line.rstrip())
            line = indent
        line += text
    if line.strip():
        lines.append(line.rstrip().rstrip(','))
    return lines


def _robot_file(args, model, recording, fitted, validation_text, result, errors) -> str:
    def vector(values):
        return '[' + ', '.join(f'{value:.4g}' for value in values) + ']'

    comments = [
        f'Robot model identified by {PROGRAM} from {args.input}: {recording.samples} samples, '
        f'{fitted} fitted; validated on {validation_text}.',
        f'Prior: {args.params_file}; identified: {", ".join(result.groups)}; the kinematics, '
        "gravity, effort limits and friction smoothing velocities are the prior's.",
        'Physically consistent fit (every link a possible body, armature and friction >= 0), '
        'regularized towards the prior where the data does not determine the parameters: '
        f'rank {result.base.rank} of {int(result.free.sum())}, condition number '
        f'{result.base.condition_number:.4g}.',
        f'RMS effort error [N m | N] per joint ({", ".join(model.joint_names)}) on the '
        f'validation data: prior {vector(errors[("prior", "validation")])}, identified '
        f'{vector(errors[("identified", "validation")])}.',
    ]
    if args.collision_sigmas:
        comments.append(f'collision_threshold: {args.collision_sigmas:g} x the identified '
                        'RMS effort error on the validation data (its residual sigma).')
    if model.payload is not None:
        comments.append(f"The prior's payload ({model.payload.mass:.6g} kg on "
                        f'{model.joint_names[model.payload.joint]}) is part of that link.')
    comments += result.notes + result.warnings
    return format_parameter_file(
        without_round_off(model_to_parameters(result.model), model.joint_names), comments)


def without_round_off(parameters, joint_names):
    """
    Return identified robot parameters with the values at the fit's round-off set to 0.0.

    A centre-of-mass coordinate, product of inertia, armature or friction coefficient whose
    magnitude is at most :data:`ROUND_OFF` times the largest of its kind among the joints (the
    products beside the largest inertia entry) becomes 0.0: values that 0.0 can take without
    another check. Masses, moments of inertia and the kinematics are left as they are, and so
    is everything if the result would not be a valid robot.

    :param parameters: the ``ros__parameters`` tree (``model_to_parameters``); not changed.
    :param joint_names: the joints.
    :return: a new tree.
    """
    tree = dict(parameters)
    places = []  # (kind, container, key)
    largest = {}
    for name in joint_names:
        joint = tree[name] = dict(parameters[name])
        if 'com' in joint:
            joint['com'] = list(joint['com'])
            places += [('com', joint['com'], index) for index in range(len(joint['com']))]
        if 'inertia' in joint:
            inertia = joint['inertia'] = dict(joint['inertia'])
            places += [('inertia', inertia, key) for key in ('ixy', 'ixz', 'iyz')
                       if key in inertia]
            largest['inertia'] = max([largest.get('inertia', 0.0)]
                                     + [abs(value) for value in inertia.values()])
        if 'armature' in joint:
            places.append(('armature', joint, 'armature'))
        if 'friction' in joint:
            friction = joint['friction'] = dict(joint['friction'])
            places += [(key, friction, key) for key in ('viscous', 'coulomb') if key in friction]
    for kind, container, key in places:
        largest[kind] = max(largest.get(kind, 0.0), abs(container[key]))
    for kind, container, key in places:
        if abs(container[key]) <= ROUND_OFF * largest[kind]:
            container[key] = 0.0
    try:
        model_from_parameters(tree, 'identified')
    except ConfigError:
        return dict(parameters)
    return tree


def _plot(path, prior, identified, validation, errors):
    import matplotlib  # there: plot_format checked it before the fit
    matplotlib.use('Agg')
    from matplotlib import pyplot
    q, qd, qdd, tau = validation
    predictions = {'prior': dynamics.inverse_dynamics_batch(prior, q, qd, qdd),
                   'identified': dynamics.inverse_dynamics_batch(identified, q, qd, qdd)}
    samples = np.arange(len(tau))
    figure, axes = pyplot.subplots(prior.dof, 1, sharex=True, squeeze=False,
                                   figsize=(8.0, 1.6 + 1.5 * prior.dof))
    for joint, axis in enumerate(axes[:, 0]):
        unit = 'N' if prior.joints[joint].is_prismatic else 'N m'
        axis.plot(samples, tau[:, joint], color='0.6', linewidth=1.0, label='measured')
        for (name, values), style in zip(predictions.items(), ('--', '-')):
            rms = errors[(name, 'validation')][joint]
            axis.plot(samples, values[:, joint], style, linewidth=1.0,
                      label=f'{name} (RMS {rms:.3g} {unit})')
        axis.set_ylabel(f'{prior.joint_names[joint]} [{unit}]')
        axis.legend(loc='upper right', fontsize='x-small', ncol=3)
    axes[-1, 0].set_xlabel('validation sample')
    figure.suptitle('Measured and predicted efforts on the validation data')
    figure.tight_layout()
    try:
        write_output(path, lambda temporary: figure.savefig(temporary, dpi=80))
    finally:
        pyplot.close(figure)


# --- Excitation ---------------------------------------------------------------------------

def _excite(args, model: RobotModel):
    """Write the excitation and print its summary; return the line that says what was written."""
    if not (math.isfinite(args.duration) and args.duration > 0.0):
        raise ConfigError(f'--duration: must be > 0 [s], got {args.duration!r}')
    if not (math.isfinite(args.rate) and args.rate > 0.0):
        raise ConfigError(f'--rate: must be > 0 [Hz], got {args.rate!r}')
    if args.limits is not None and args.urdf is not None:
        raise ConfigError('--limits and --urdf: give one of them')
    if args.limits is not None:
        limits = default_limits(model, _parse_limits(args.limits, model), '--limits')
    elif args.urdf is not None:
        limits = default_limits(model, urdf_limits(args.urdf, model), args.urdf)
    else:
        limits = default_limits(model)
    _compile(['regressor', 'CSV writer'])
    excitation = excitation_trajectory(model, args.duration, args.rate, limits)
    band = excitation.harmonics / excitation.period
    lines = [f'{PROGRAM}: excitation for {args.params_file}: a Fourier series of '
             f'{excitation.harmonics} harmonics of 1/{excitation.period:.4g} s (up to '
             f'{band:.3g} Hz), at rest at the start and end of every period',
             f'condition number of the stacked regressor {excitation.condition_number:.4g} '
             f'(rank {excitation.rank}; the best random draw had '
             f'{excitation.initial_condition_number:.4g})',
             'limits (the trajectory uses 90 % of each range and velocity limit):']
    for index, joint in enumerate(model.joints):
        unit = ('m', 'm/s') if joint.is_prismatic else ('rad', 'rad/s')
        lines.append(f'  {joint.name}: [{limits.lower[index]:.4g}, {limits.upper[index]:.4g}] '
                     f'{unit[0]}, {limits.velocity[index]:.4g} {unit[1]} '
                     f'({limits.sources[index]})')
    columns = {}
    for kind, values in (('position', excitation.position), ('velocity', excitation.velocity),
                         ('acceleration', excitation.acceleration)):
        columns.update((f'{kind}.{name}', values[:, index])
                       for index, name in enumerate(model.joint_names))
    write_csv(args.excite, excitation.time, columns, header_comments=[lines[0], lines[1]])
    print('\n'.join(lines), flush=True)
    return [f'wrote {args.excite} ({len(excitation.time)} samples, {args.duration:g} s at '
            f'{args.rate:g} Hz)']


def _parse_limits(text: str, model: RobotModel):
    entries = text.split(',')
    if len(entries) != model.dof:
        raise ConfigError(f'--limits: expected {model.dof} entries LOWER:UPPER[:VELOCITY] '
                          f'(joints {", ".join(model.joint_names)}), got {len(entries)}: '
                          f'{text!r}')
    limits = {}
    for name, entry in zip(model.joint_names, entries):
        fields = entry.split(':')
        try:
            values = [float(field) for field in fields]
        except ValueError:
            values = []
        if len(values) not in (2, 3):
            raise ConfigError(f'--limits: {name}: expected LOWER:UPPER[:VELOCITY] numbers, '
                              f'got {entry!r}')
        limits[name] = (values[0], values[1], values[2] if len(values) == 3 else None)
    return limits


def urdf_limits(path, model: RobotModel):
    """
    Return the ``<limit lower upper velocity>`` of the model's joints in a URDF.

    :param path: the URDF file.
    :param model: the robot (its joint names are the URDF's joint names).
    :return: joint name -> (lower, upper, velocity), None where the URDF has none (a
        continuous joint has no position limits).
    :raises ConfigError: for a file that cannot be read or parsed, or bad numbers.
    """
    try:
        robot = ElementTree.parse(path).getroot()
    except OSError as error:
        raise ConfigError(f'{path}: cannot read: {error.strerror}') from error
    except ElementTree.ParseError as error:
        raise ConfigError(f'{path}: not valid XML: {error}') from error
    limits = {}
    for element in robot.iter('joint'):
        name = element.get('name')
        limit = element.find('limit')
        if name not in model.joint_names or limit is None:
            continue
        values = []
        for key in ('lower', 'upper', 'velocity'):
            text = limit.get(key)
            try:
                value = None if text is None or element.get('type') == 'continuous' \
                    and key != 'velocity' else float(text)
            except ValueError:
                raise ConfigError(f'{path}: joint {name}: limit {key}: not a number, got '
                                  f'{text!r}') from None
            values.append(None if value is not None and key == 'velocity' and value <= 0.0
                          else value)
        limits[name] = tuple(values)
    return limits


if __name__ == '__main__':
    sys.exit(main())
