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
Command-line tool: the joint efforts along a recorded or planned motion, for sizing and CI.

Usage::

    torque_profile --params-file config/seed_robot.yaml motion.csv --output efforts.csv \
        --plot efforts.png --check-limits

The input is a CSV file or a ROS 2 bag of ``sensor_msgs/JointState`` (read by
:func:`~inverse_dynamics.offline.recording.read_recording`). Missing velocities and accelerations
    are
derived by :func:`~inverse_dynamics.offline.recording.complete` (zero-phase Savitzky-Golay). Every
sample's effort tau = M(q) qdd + C(q, qd) qd + g(q) + tau_f [N m | N] comes from one compiled
batch, the same RNEA as the node's, and is not saturated to the effort limits: the summary
compares its peak with them instead. The table per joint: peak |tau| and its time, the RMS of
tau over time (sqrt(integral tau^2 dt / T), trapezoidal rule: the figure a drive's continuous
rating is compared with), peak |qd|, peak mechanical power |tau qd| [W] and peak |tau| /
effort_limit. The four terms (M qdd, C qd, g, tau_f) are computed only for ``--output`` and
``--plot``. A recording with efforts (what the joints exerted) also gets what the environment
did: the node's momentum observer along the samples (``--observer-gain``) gives the external
efforts r, and effort - tau the residual; both go into ``--output`` (``external.<joint>``,
``residual.<joint>``) and the plot, and the summary lists their peaks and RMS. With collision
thresholds (``--collision-threshold``, or the robot file's ``collision_threshold``), the
summary and the plot list the collisions they find, as the node would (``--collision-hold``).

Exit codes: 0; 1 for an error (one line on stderr); 2 for a usage error; 3 with
``--check-limits`` when a sample's |tau| exceeds its joint's effort limit. Never imports ROS;
rosbags and matplotlib are imported only to read or write a bag and to plot.
"""

import argparse
import os
import sys
from typing import Optional

from inverse_dynamics.mathematics.compilation import (
    compile_kernels, idle_cores, report_compiles)
from inverse_dynamics.mathematics.model import check_number, ConfigError, model_warnings
from inverse_dynamics.mathematics.observer import check_gain
from inverse_dynamics.node.options import NODE_OPTIONS
from inverse_dynamics.offline.bags import ROSBAGS_HINT, write_joint_state_bag
from inverse_dynamics.offline.csv_files import write_csv
from inverse_dynamics.offline.outputs import Outputs, plot_format
from inverse_dynamics.offline.profiles import (
    _effort_unit, _format_ns, _speed_unit, _stamp_offset, compute_efforts, compute_external,
    compute_terms, describe_time, detect_collisions, Exceedance, exceedances, plot_profile,
    ProfileSummary, summarize, TERMS, time_text)
from inverse_dynamics.offline.recording import complete, read_recording
from inverse_dynamics.robot_files.params_file import load_model
from inverse_dynamics.tools.cli import ArgumentParser, fail
import numpy as np


PROGRAM = 'torque_profile'
EXIT_LIMIT_EXCEEDED = 3
OUTPUT_TOPIC = '/joint_torques'
PROGRESS_SAMPLES = 20_000  # longer inputs show a progress bar (on a terminal)
# The node's defaults, so that the offline estimate is the one the node would publish.
_DEFAULTS = {option.name: option.default for option in NODE_OPTIONS}
_STAMP_LIMIT_NS = 2 ** 31 * 1_000_000_000  # builtin_interfaces/Time.sec is an int32


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``torque_profile``."""
    parser = ArgumentParser(
        prog=PROGRAM,
        description='Compute the joint efforts tau = M(q) qdd + C(q, qd) qd + g(q) + tau_f '
                    'along a recorded or planned motion (a CSV file or a ROS 2 bag of '
                    'JointState) and print, per joint, peak |tau|, RMS tau, peak |qd|, peak '
                    '|tau qd| and the share of the effort limit used.',
        epilog='Missing velocities and accelerations are derived from the positions (zero-phase '
               'Savitzky-Golay). Efforts are not saturated. Exit codes: 0 done, 1 error, '
               '2 usage error, 3 an effort limit exceeded (with --check-limits). Units: SI.')
    parser.add_argument('--params-file', required=True, metavar='FILE',
                        help="robot parameter YAML file (the node's --params-file)")
    parser.add_argument('input', metavar='INPUT',
                        help='a CSV file (time, position.<joint>, optionally velocity.<joint>, '
                             'acceleration.<joint>) or a ROS 2 bag (directory, .mcap or .db3)')
    parser.add_argument('--topic', default='/joint_states',
                        help='for a bag: the sensor_msgs/JointState topic (default: '
                             '%(default)s)')
    parser.add_argument('--output', metavar='OUT.csv',
                        help='write time, effort.<joint> and the terms inertial.<joint>, '
                             'coriolis.<joint>, gravity.<joint>, friction.<joint> as CSV')
    parser.add_argument('--output-bag', metavar='OUT_BAG',
                        help=f'write a new ROS 2 bag (MCAP) of JointState on {OUTPUT_TOPIC}, '
                             'one per input sample with its stamp (effort = tau)')
    parser.add_argument('--plot', metavar='OUT.png',
                        help='draw tau, its terms and the effort limits per joint over time '
                             '(the suffix chooses the format: .png, .svg, .pdf, ...)')
    parser.add_argument('--check-limits', action='store_true',
                        help='exit 3 if |tau| exceeds an effort limit anywhere, naming the '
                             'joint and the time')
    external = parser.add_argument_group(
        'external efforts (a recording with efforts)',
        "The node's momentum observer along the samples: external.<joint> (r) and "
        'residual.<joint> (effort - tau) in --output and the plot, and collisions.')
    external.add_argument('--observer-gain', type=float, metavar='K',
                          help="the observer gain [1/s] (default: the node's, "
                               f'{_DEFAULTS["observer_gain"]:g})')
    external.add_argument('--collision-threshold', metavar='T',
                          help='list the collisions at these thresholds [N m | N]: one for '
                               'every joint, or one per joint, comma-separated (0: that joint '
                               "never triggers; default: the robot file's collision_threshold)")
    external.add_argument('--collision-hold', type=float, metavar='S',
                          help='a collision ends when every joint was within its threshold for '
                               f"this long [s] (default: the node's, "
                               f'{_DEFAULTS["collision_hold"]:g})')
    return parser


class Progress:
    """A progress bar on one line of a terminal, over weighted steps; silent when disabled."""

    WIDTH = 30

    def __init__(self, stream, enabled: bool):
        """
        Make the bar.

        :param stream: where to draw it (stderr).
        :param enabled: draw anything at all.
        """
        self.stream = stream
        self.enabled = enabled
        self.weights = {}
        self.total = 1.0
        self.done = 0.0
        self.drawn = 0  # characters on the line

    def plan(self, steps):
        """
        Set the steps to come and their weights (their expected shares of the time).

        :param steps: (label, weight) pairs, in order.
        """
        self.weights = dict(steps)
        self.total = sum(self.weights.values()) or 1.0
        self.done = 0.0

    def show(self, label: str, fraction: float = 0.0):
        """
        Draw the bar ``fraction`` (0 to 1) of the way through step ``label``.

        :param label: the step.
        :param fraction: how far that step is.
        """
        if not self.enabled:
            return
        share = min(1.0, (self.done + fraction * self.weights.get(label, 0.0)) / self.total)
        filled = int(round(share * self.WIDTH))
        line = (f'{PROGRAM}: [{"#" * filled}{"." * (self.WIDTH - filled)}] '
                f'{100 * share:3.0f} % {label:<16}')
        self.stream.write('\r' + line)
        self.stream.flush()
        self.drawn = max(self.drawn, len(line))

    def finish(self, label: str):
        """Count step ``label`` as done, and draw it so."""
        self.done += self.weights.get(label, 0.0)
        self.show(label)

    def clear(self):
        """Remove the bar, so that the next output starts on a clean line."""
        if self.drawn:
            self.stream.write('\r' + ' ' * self.drawn + '\r')
            self.stream.flush()
            self.drawn = 0


# --- Checks ---------------------------------------------------------------------------------

def _check_finite(recording, values, what: str) -> None:
    finite = np.isfinite(values)
    if finite.all():
        return
    row, joint = (int(index) for index in np.argwhere(~finite)[0])
    raise ConfigError(f'{recording.source}: {what}.{recording.joint_names[joint]} at '
                      f'{describe_time(recording, row)}: must be finite, got '
                      f'{float(values[row, joint])!r}')


def _check_outputs(args, outputs: Outputs) -> Optional[str]:
    """Check every output before any work (and reserve it); return the plot's format."""
    image_format = None if args.plot is None else plot_format(args.plot)
    if args.output_bag is not None:
        try:
            import rosbags  # noqa: F401 - only whether it is there
        except ImportError as error:
            raise ConfigError(f'--output-bag: {ROSBAGS_HINT}') from error
    for option, path, directory in (('--output', args.output, False),
                                    ('--output-bag', args.output_bag, True),
                                    ('--plot', args.plot, False)):
        if path is not None:
            outputs.add(path, option, directory)
    return image_format


# --- Outputs --------------------------------------------------------------------------------

def header_lines(recording, completed, params_file: str):
    """
    Return the lines that say where the efforts come from (atop the summary and the CSV).

    :param recording: the recording as read.
    :param completed: the recording with its derived rates.
    :param params_file: the robot file's name.
    :return: a list of one-line strings.
    """
    lines = [f'joint efforts of {params_file} along {recording.source}: {recording.samples} '
             f'samples, t = {time_text(recording, 0)} to {time_text(recording, -1)} s']
    offset = _stamp_offset(recording)
    if offset:
        lines.append(f'time [s] counts from the first header stamp, {_format_ns(offset)} s')
    given = [kind for kind in ('velocity', 'acceleration')
             if getattr(recording, kind) is not None]
    if given:
        lines.append(f'{" and ".join(given)} from the input')
    lines.extend(completed.notes)
    return lines


def write_efforts_csv(path, model, recording, tau, terms, lines, external=None) -> None:
    """
    Write time, effort.<joint>, the four terms and r and the residual per joint (atomically).

    :param path: the file.
    :param model: the robot.
    :param recording: the recording (its time column is written) [s].
    :param tau: efforts [N m | N], shape (samples, dof).
    :param terms: the four terms [N m | N], as :func:`compute_terms` returns them.
    :param lines: header comment lines (where the numbers come from).
    :param external: the observer's :class:`~inverse_dynamics.offline.profiles.
        ExternalEfforts` (None: no efforts in the recording, no such columns).
    :raises ConfigError: if the file cannot be written.
    """
    joints = model.joint_names
    units = ', '.join(f'{joint} [{_effort_unit(model, place)}]'
                      for place, joint in enumerate(joints))
    comments = [*lines,
                'effort = inertial + coriolis + gravity + friction (M(q) qdd, C(q, qd) qd, '
                'g(q), tau_f(qd)) to round-off, not saturated to the effort limits',
                f'units: time [s]; efforts and terms of {units}']
    columns = {f'effort.{joint}': tau[:, place] for place, joint in enumerate(joints)}
    for name in TERMS:
        columns.update((f'{name}.{joint}', terms[name][:, place])
                       for place, joint in enumerate(joints))
    if external is not None:
        gains = ', '.join(f'{value:g}' for value in sorted(set(external.gain.tolist())))
        comments.append(f"external = the momentum observer's external efforts (K = {gains} "
                        '1/s); residual = the recorded effort - effort')
        for name, values in (('external', external.torques), ('residual', external.residual)):
            columns.update((f'{name}.{joint}', values[:, place])
                           for place, joint in enumerate(joints))
    write_csv(path, recording.time, columns, header_comments=comments)


def format_summary(model, summary: ProfileSummary, lines, external=None, thresholds=None,
                   collisions=(), hold: float = 0.0) -> str:
    """
    Return the summary as printed: the lines saying where the efforts come from, the table.

    :param model: the robot.
    :param summary: the numbers.
    :param lines: the lines above the table.
    :param external: the observer's :class:`~inverse_dynamics.offline.profiles.
        ExternalEfforts` (None: the recording has no efforts).
    :param thresholds: the collision thresholds per joint [N m | N] (None: none).
    :param collisions: the collisions they found.
    :param hold: the collision hold [s].
    :return: the text, ending in a newline.
    """
    width = max(5, *(len(joint) for joint in model.joint_names))
    rows = [f'{"joint":<{width}}  {"peak |tau|":>14}  {"at t [s]":>9}  {"RMS tau":>14}  '
            f'{"peak |qd|":>16}  {"peak |tau qd|":>13}  {"effort limit":>14}  '
            f'{"peak/limit":>10}']
    for joint, name in enumerate(model.joint_names):
        unit = _effort_unit(model, joint)
        limit = summary.limit[joint]
        used = (f'{limit:>10.4f} {unit:<3}  {100 * summary.share[joint]:>8.1f} %'
                if np.isfinite(limit) else f'{"none":>14}  {"-":>10}')
        rows.append(f'{name:<{width}}  {summary.peak[joint]:>10.4f} {unit:<3}  '
                    f'{summary.peak_time[joint]:>9.4f}  {summary.rms[joint]:>10.4f} {unit:<3}  '
                    f'{summary.peak_speed[joint]:>10.4f} {_speed_unit(model, joint):<5}  '
                    f'{summary.peak_power[joint]:>11.4f} W  {used}')
    rows.append('RMS over time (trapezoidal rule); peak/limit = peak |tau| / effort_limit (the '
                'efforts are not saturated)')
    if external is not None:
        rows += external_lines(model, summary, external, thresholds, collisions, hold)
    return '\n'.join([*lines, *rows]) + '\n'


def external_lines(model, summary, external, thresholds, collisions, hold: float):
    """Return the summary's lines on the external efforts and the collisions."""
    gains = sorted(set(external.gain.tolist()))
    gain = ', '.join(f'{value:g}' for value in gains)
    width = max(5, *(len(joint) for joint in model.joint_names))
    time = external.time
    rows = ['', f'external efforts r (momentum observer, K = {gain} 1/s) and residual = '
                'effort - tau:',
            f'{"joint":<{width}}  {"peak |r|":>14}  {"at t [s]":>9}  {"RMS residual":>14}  '
            f'{"threshold":>14}']
    for joint, name in enumerate(model.joint_names):
        unit = _effort_unit(model, joint)
        values = np.abs(external.torques[:, joint])
        row = int(np.argmax(values))
        limit = 'none' if thresholds is None or not thresholds[joint] else \
            f'{thresholds[joint]:>10.4f} {unit:<3}'
        rms = float(np.sqrt(np.mean(np.square(external.residual[:, joint]))))
        rows.append(f'{name:<{width}}  {values[row]:>10.4f} {unit:<3}  {time[row]:>9.4f}  '
                    f'{rms:>10.4f} {unit:<3}  {limit:>14}')
    if external.restarts:
        reasons = ', '.join(f'{reason} at t = {time[row]!r} s'
                            for row, reason in external.restarts[:5])
        more = f' and {len(external.restarts) - 5} more' if len(external.restarts) > 5 else ''
        rows.append(f'the observer started over at stamp faults: {reasons}{more}')
    if thresholds is None:
        return rows
    rows.append(f'collisions (|r| beyond a threshold; over when all were within for {hold:g} '
                f's): {len(collisions)}')
    rows += [f'  {collision.describe()}' for collision in collisions]
    return rows


def exceedance_line(model, recording, tau, found: Exceedance) -> str:
    """
    Return the one line that names a joint over its limit, and when.

    :param model: the robot.
    :param recording: the recording (for the times).
    :param tau: efforts [N m | N], shape (samples, dof).
    :param found: where the joint exceeds its limit.
    :return: the line.
    """
    joint = found.joint
    unit = _effort_unit(model, joint)
    return (f'{model.joint_names[joint]} exceeds its effort limit '
            f'{model.effort_limits[joint]:g} {unit} at {describe_time(recording, found.first)}'
            f' (tau = {tau[found.first, joint]:.4f} {unit}); {found.samples} of '
            f'{recording.samples} samples exceed it, the most at '
            f'{describe_time(recording, found.peak)} (|tau| = '
            f'{abs(tau[found.peak, joint]):.4f} {unit})')


# --- The program ----------------------------------------------------------------------------

# The steps' times per sample, relative, for the progress bar (a 6-joint arm, 1e5 samples).
_STEP_WEIGHTS = {'deriving rates': 0.5, 'efforts': 1.0, 'terms': 1.5, 'external efforts': 4.0,
                 'writing the CSV': 4.0, 'writing the bag': 15.0, 'plotting': 2.0}


class _Observing:
    """The observer's settings of a run: gain, gap, thresholds (None: none), hold."""

    def __init__(self, gain, max_gap, thresholds, hold, given):
        self.gain, self.max_gap, self.thresholds, self.hold = gain, max_gap, thresholds, hold
        self.given = given  # the observer options on the command line


def _observer_settings(args, model) -> _Observing:
    """Return the checked observer settings (the node's defaults where not given)."""
    given = [option for option, value in (('--observer-gain', args.observer_gain),
                                          ('--collision-threshold', args.collision_threshold),
                                          ('--collision-hold', args.collision_hold))
             if value is not None]
    gain = _DEFAULTS['observer_gain'] if args.observer_gain is None else args.observer_gain
    try:
        gain = check_gain(model, gain, '--observer-gain')
    except ValueError as error:
        raise ConfigError(str(error)) from error
    hold = _DEFAULTS['collision_hold'] if args.collision_hold is None else args.collision_hold
    hold = check_number(hold, '--collision-hold', minimum=0.0, limit=None)
    thresholds = None
    if args.collision_threshold is not None:
        thresholds = _thresholds(args.collision_threshold, model)
    elif model.collision_thresholds.any():
        thresholds = model.collision_thresholds
    return _Observing(gain, _DEFAULTS['max_stamp_gap'], thresholds, hold, given)


def _thresholds(text: str, model) -> np.ndarray:
    where = '--collision-threshold'
    try:
        values = [float(item) for item in text.split(',')]
    except ValueError:
        raise ConfigError(f'{where}: expected a number or {model.dof} comma-separated numbers '
                          f'[N m | N], got {text!r}') from None
    if len(values) not in (1, model.dof):
        raise ConfigError(f'{where}: expected 1 or {model.dof} values (joints '
                          f'{", ".join(model.joint_names)}), got {len(values)}: {text!r}')
    for value in values:
        check_number(value, where, minimum=0.0, limit=None)
    return np.array(values * (model.dof if len(values) == 1 else 1), dtype=float)


def _run(args, progress: Progress) -> int:
    model = load_model(args.params_file)
    if args.check_limits and not np.isfinite(model.effort_limits).any():
        raise ConfigError(f'--check-limits: {args.params_file} sets no effort_limit, so there '
                          'is nothing to check')
    observing = _observer_settings(args, model)
    with Outputs() as outputs:  # written all or none, at the end
        image_format = _check_outputs(args, outputs)
        completed, tau, summary, lines, external, collisions = _work(
            args, progress, model, image_format, observing)
        outputs.commit()
    progress.clear()
    sys.stdout.write(format_summary(model, summary, lines, external, observing.thresholds,
                                    collisions, observing.hold))
    for path in (args.output, args.output_bag, args.plot):
        if path is not None:
            sys.stdout.write(f'wrote {path}\n')
    sys.stdout.flush()
    if args.check_limits:
        found = exceedances(tau, model.effort_limits)
        for exceedance in found:
            print(f'{PROGRAM}: {exceedance_line(model, completed, tau, exceedance)}',
                  file=sys.stderr)
        if found:
            return EXIT_LIMIT_EXCEEDED
    return 0


def _work(args, progress: Progress, model, image_format, observing):
    """Compute the efforts (and the external ones) and write the outputs; return the results."""
    for warning in model_warnings(model):
        print(f'{PROGRAM}: warning: {warning}', file=sys.stderr)
    # After an install, the first run compiles the kernels it uses and says so (the reader's on
    # its first call, the others below, a process per idle core); later runs load them.
    report_compiles(lambda line: print(f'{PROGRAM}: {line}', file=sys.stderr, flush=True))
    recording = read_recording(args.input, model.joint_names, args.topic)
    for kind in ('position', 'velocity', 'acceleration', 'effort'):
        if getattr(recording, kind) is not None:
            _check_finite(recording, getattr(recording, kind), kind)
    if recording.effort is None and observing.given:
        raise ConfigError(f'{observing.given[0]}: {recording.source} has no efforts (a CSV '
                          'needs effort.<joint> columns, a bag JointStates with effort), so '
                          'there are no external efforts to estimate')
    if args.output_bag is not None:
        _check_stamps(recording)
    with_terms = args.output is not None or args.plot is not None
    derives = recording.velocity is None or recording.acceleration is None
    observed = recording.effort is not None
    steps = [('deriving rates', derives), ('efforts', True), ('terms', with_terms),
             ('external efforts', observed),
             ('writing the CSV', args.output is not None),
             ('writing the bag', args.output_bag is not None), ('plotting', args.plot is not None)]
    compile_kernels(['batches', 'profile summary'] + (['terms'] if with_terms else [])
                    + (['CSV writer'] if args.output is not None else [])
                    + (['observer'] if observed else []),
                    processes=idle_cores(2))
    progress.enabled = progress.enabled and recording.samples > PROGRESS_SAMPLES
    progress.plan([(label, _STEP_WEIGHTS[label]) for label, wanted in steps if wanted])

    def step(label, work):
        progress.show(label)
        result = work()
        progress.finish(label)
        return result

    completed = step('deriving rates', lambda: complete(recording)) if derives else recording
    tau = step('efforts', lambda: compute_efforts(model, completed, progress))
    _check_finite(completed, tau, 'effort')
    terms = step('terms', lambda: compute_terms(model, completed, progress)) if with_terms \
        else None
    external = collisions = None
    if observed:
        external = step('external efforts', lambda: compute_external(
            model, completed, tau, observing.gain, observing.max_gap))
        if observing.thresholds is not None:
            collisions = detect_collisions(model, completed, external.torques,
                                           observing.thresholds, observing.hold)
    summary = summarize(completed.time, tau, completed.velocity, model.effort_limits)
    lines = header_lines(recording, completed, args.params_file)
    if args.output is not None:
        step('writing the CSV', lambda: write_efforts_csv(args.output, model, completed, tau,
                                                          terms, lines, external))
    if args.output_bag is not None:
        step('writing the bag', lambda: write_joint_state_bag(
            args.output_bag, recording.stamps_ns, model.joint_names, completed.position,
            completed.velocity, tau, topic=OUTPUT_TOPIC))
    if args.plot is not None:
        title = (f'{os.path.basename(args.input.rstrip(os.sep))} on '
                 f'{os.path.basename(args.params_file)}')
        step('plotting', lambda: plot_profile(args.plot, image_format, model, completed, tau,
                                              terms, title, external, observing.thresholds,
                                              collisions or ()))
    return completed, tau, summary, lines, external, collisions or ()


def _check_stamps(recording) -> None:
    stamps = recording.stamps_ns
    if stamps.min() < 0 or stamps.max() >= _STAMP_LIMIT_NS:
        row = int(np.argmin(stamps)) if stamps.min() < 0 else int(np.argmax(stamps))
        raise ConfigError(f'--output-bag: {recording.source}: {describe_time(recording, row)} '
                          'cannot be a message stamp (builtin_interfaces/Time holds 0 to '
                          '2^31 s)')


def main(argv=None) -> int:
    """
    Run the tool.

    :param argv: arguments without the program name (default: ``sys.argv[1:]``).
    :return: the exit code: 0 done, 1 an error, 3 an effort limit exceeded (--check-limits).
    """
    args = build_parser().parse_args(sys.argv[1:] if argv is None else argv)
    progress = Progress(sys.stderr, enabled=sys.stderr.isatty())
    try:
        return _run(args, progress)
    except ConfigError as error:
        progress.clear()
        return fail(PROGRAM, error)
    except KeyboardInterrupt:  # the writers leave no partial file behind
        progress.clear()
        return 130


if __name__ == '__main__':
    sys.exit(main())
