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
:func:`~inverse_dynamics.recording.read_recording`). Missing velocities and accelerations are
derived by :func:`~inverse_dynamics.recording.complete` (zero-phase Savitzky-Golay). Every
sample's effort tau = M(q) qdd + C(q, qd) qd + g(q) + tau_f [N m | N] comes from one compiled
batch, the same RNEA as the node's, and is not saturated to the effort limits: the summary
compares its peak with them instead. The table per joint: peak |tau| and its time, the RMS of
tau over time (sqrt(integral tau^2 dt / T), trapezoidal rule: the figure a drive's continuous
rating is compared with), peak |qd|, peak mechanical power |tau qd| [W] and peak |tau| /
effort_limit. The four terms (M qdd, C qd, g, tau_f) are computed only for ``--output`` and
``--plot``.

Exit codes: 0; 1 for an error (one line on stderr); 2 for a usage error; 3 with
``--check-limits`` when a sample's |tau| exceeds its joint's effort limit. Never imports ROS;
rosbags and matplotlib are imported only to read or write a bag and to plot.
"""

import argparse
from dataclasses import dataclass
import os
import sys
from typing import Optional
import uuid

from inverse_dynamics.cli import ArgumentParser, fail
from inverse_dynamics.dynamics import (
    compile_kernels, COMPILING_MESSAGE, inverse_dynamics_terms_batch, kernels_cached, prepare,
    register_kernels)
from inverse_dynamics.model import ConfigError, model_warnings
from inverse_dynamics.params_file import load_model
from inverse_dynamics.recording import (
    available_cores, complete, map_in_threads, read_recording, ROSBAGS_HINT, write_csv,
    write_joint_state_bag)
from numba import njit
import numpy as np

PROGRAM = 'torque_profile'
EXIT_LIMIT_EXCEEDED = 3
OUTPUT_TOPIC = '/joint_torques'
TERMS = ('inertial', 'coriolis', 'gravity', 'friction')
MATPLOTLIB_HINT = ('plotting needs the Python package matplotlib: pip install matplotlib (or '
                   'run make in the inverse_dynamics repository)')
PROGRESS_SAMPLES = 20_000  # longer inputs show a progress bar (on a terminal)
_BLOCK = 1 << 16  # samples per compiled call: progress updates, and writable copies stay small
_STAMP_LIMIT_NS = 2 ** 31 * 1_000_000_000  # builtin_interfaces/Time.sec is an int32
# Plot: what each line is, and its colour (also read back by the tests).
PLOT_LINES = (
    ('effort', r'effort $\tau$', '#000000'),
    ('inertial', r'$M(q)\,\ddot q$', '#1f77b4'),
    ('coriolis', r'$C(q, \dot q)\,\dot q$', '#2ca02c'),
    ('gravity', r'$g(q)$', '#9467bd'),
    ('friction', r'$\tau_f(\dot q)$', '#ff7f0e'),
)
LIMIT_COLOUR = '#d62728'
PLOT_DPI = 80
_PLOT_WIDTH = 10.0  # [in]
_PANEL_HEIGHT = 1.7  # [in]
_PLOT_POINTS = 2000  # min/max pairs per line: about two per pixel column, peaks kept
_LIMIT_IN_VIEW = 2.0  # a limit beyond this multiple of the peak is written, not drawn
_EFFORT_WIDTH = 2.6  # [pt]
_TERM_WIDTH = 1.1  # [pt]
_LIMIT_WIDTH = 1.8  # [pt]: two pixels at PLOT_DPI, so that its colour shows unblended


@dataclass(frozen=True, eq=False)
class ProfileSummary:
    """
    What the summary table shows, per joint (arrays of shape (dof,), model joint order).

    ``peak`` max |tau| [N m | N] and ``peak_time`` its (first) time [s]; ``rms`` sqrt(integral
    tau^2 dt / T) [N m | N] by the trapezoidal rule over the recording's span T; ``peak_speed``
    max |qd| [rad/s | m/s]; ``peak_power`` max |tau qd| [W]; ``limit`` the effort limit
    [N m | N] (inf: none); ``share`` peak / limit (nan where there is no limit).
    """

    peak: np.ndarray
    peak_time: np.ndarray
    rms: np.ndarray
    peak_speed: np.ndarray
    peak_power: np.ndarray
    limit: np.ndarray
    share: np.ndarray


@njit(cache=True, nogil=True)
def _summary_pass(time, effort, velocity, peak, peak_row, integral, peak_speed, peak_power):
    """Accumulate the summary in one pass: no temporaries the size of the input."""
    samples, dof = effort.shape
    for k in range(samples):
        # The trapezoidal rule as weights per sample: half the span of its two neighbours.
        weight = 0.5 * (time[min(k + 1, samples - 1)] - time[max(k - 1, 0)])
        for j in range(dof):
            tau = effort[k, j]
            size = abs(tau)
            if size > peak[j]:
                peak[j] = size
                peak_row[j] = k
            integral[j] += weight * tau * tau
            peak_speed[j] = max(peak_speed[j], abs(velocity[k, j]))
            peak_power[j] = max(peak_power[j], abs(tau * velocity[k, j]))


def summarize(time, effort, velocity, limits) -> ProfileSummary:
    """
    Return the summary of a profile.

    :param time: sample times [s], shape (samples,), strictly increasing, at least 2.
    :param effort: tau [N m | N], shape (samples, dof), finite.
    :param velocity: qd [rad/s | m/s], shape (samples, dof), finite.
    :param limits: effort limits [N m | N], shape (dof,); inf where there is none.
    :return: a :class:`ProfileSummary`.
    """
    time = np.ascontiguousarray(time, dtype=np.float64)
    effort = np.ascontiguousarray(effort, dtype=np.float64)
    velocity = np.ascontiguousarray(velocity, dtype=np.float64)
    limits = np.asarray(limits, dtype=np.float64)
    dof = effort.shape[1]
    peak, integral, peak_speed, peak_power = (np.zeros(dof) for _ in range(4))
    peak_row = np.zeros(dof, dtype=np.int64)
    _summary_pass(time, effort, velocity, peak, peak_row, integral, peak_speed, peak_power)
    with np.errstate(invalid='ignore'):
        share = np.where(np.isfinite(limits), peak / limits, np.nan)
    return ProfileSummary(peak=peak, peak_time=time[peak_row],
                          rms=np.sqrt(integral / (time[-1] - time[0])), peak_speed=peak_speed,
                          peak_power=peak_power, limit=limits, share=share)


@dataclass(frozen=True)
class Exceedance:
    """Where one joint's |tau| exceeds its effort limit: ``first`` and ``peak`` are rows."""

    joint: int
    first: int
    samples: int
    peak: int


def exceedances(effort, limits):
    """
    Return where |tau| > effort_limit, per joint that exceeds its limit.

    :param effort: tau [N m | N], shape (samples, dof).
    :param limits: effort limits [N m | N], shape (dof,); inf where there is none.
    :return: a list of :class:`Exceedance`, in model joint order.
    """
    magnitude = np.abs(effort)
    over = magnitude > limits
    found = []
    for joint in np.flatnonzero(over.any(axis=0)).tolist():
        found.append(Exceedance(joint=joint, first=int(np.argmax(over[:, joint])),
                                samples=int(over[:, joint].sum()),
                                peak=int(np.argmax(magnitude[:, joint]))))
    return found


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


def _blocks(samples: int):
    for first in range(0, samples, _BLOCK):
        yield slice(first, min(first + _BLOCK, samples))


def _writable(values, rows) -> np.ndarray:
    # numba compiles read-only arrays (the recording's) as a type of their own, which
    # compile_kernels() does not prepare: a copy keeps to the compiled, cached code.
    return np.array(values[rows])


def compute_efforts(model, recording, progress=None) -> np.ndarray:
    """
    Return tau of every sample: compiled batches over the recording's rates, one per core.

    :param model: the robot.
    :param recording: a recording with velocity and acceleration (see ``complete``).
    :param progress: a :class:`Progress` to advance (step ``efforts``), or None.
    :return: tau [N m | N], shape (samples, dof).
    """
    prepared = prepare(model)
    tau = np.empty((recording.samples, model.dof))

    def block(rows):
        qd = _writable(recording.velocity, rows)
        prepared.inverse_dynamics_batch_into(
            _writable(recording.position, rows), qd, _writable(recording.acceleration, rows),
            qd, tau[rows])
        return rows

    for rows in map_in_threads(block, _blocks(recording.samples), available_cores()):
        if progress is not None:
            progress.show('efforts', rows.stop / recording.samples)
    return tau


def compute_terms(model, recording, progress=None):
    """
    Return the four terms of tau of every sample: M qdd, C qd, g and tau_f.

    :param model: the robot.
    :param recording: a recording with velocity and acceleration.
    :param progress: a :class:`Progress` to advance (step ``terms``), or None.
    :return: {name: array of shape (samples, dof) [N m | N]} for the names in :data:`TERMS`.
    """
    terms = {name: np.empty((recording.samples, model.dof)) for name in TERMS}

    def block(rows):
        values = inverse_dynamics_terms_batch(
            model, *(_writable(values, rows) for values in (
                recording.position, recording.velocity, recording.acceleration)))
        for name in TERMS:
            terms[name][rows] = values[name]
        return rows

    for rows in map_in_threads(block, _blocks(recording.samples), available_cores()):
        if progress is not None:
            progress.show('terms', rows.stop / recording.samples)
    return terms


# --- Times in messages ----------------------------------------------------------------------

def _stamp_offset(recording) -> int:
    """Return the first header stamp [ns] for a bag (its time counts from it); 0 for a CSV."""
    return int(recording.stamps_ns[0]) - int(np.round(recording.time[0] * 1e9))


def _format_ns(stamp_ns: int) -> str:
    seconds, nanoseconds = divmod(int(stamp_ns), 1_000_000_000)
    return f'{seconds}.{nanoseconds:09d}'


def describe_time(recording, row: int) -> str:
    """
    Return ``t = ... s`` of a sample, with the header stamp for a bag.

    :param recording: the recording.
    :param row: the sample.
    :return: a CSV time as written (``t = 0.25 s``), or a bag's time since its first stamp and
        the stamp itself (``t = 0.25 s (stamp 1700000000.373456789 s)``), exactly.
    """
    offset = _stamp_offset(recording)
    if not offset:
        return f't = {float(recording.time[row])!r} s'
    since = _format_ns(int(recording.stamps_ns[row]) - int(recording.stamps_ns[0]))
    since = since.rstrip('0').rstrip('.')
    return f't = {since} s (stamp {_format_ns(recording.stamps_ns[row])} s)'


# --- Checks ---------------------------------------------------------------------------------

def _check_finite(recording, values, what: str) -> None:
    finite = np.isfinite(values)
    if finite.all():
        return
    row, joint = (int(index) for index in np.argwhere(~finite)[0])
    raise ConfigError(f'{recording.source}: {what}.{recording.joint_names[joint]} at '
                      f'{describe_time(recording, row)}: must be finite, got '
                      f'{float(values[row, joint])!r}')


def _check_output_directory(option: str, path: str) -> None:
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise ConfigError(f'{option}: {os.path.abspath(path)}: no such directory {directory}')


def _plot_format(path: str) -> str:
    """Return the image format of ``path``'s suffix, or raise ConfigError."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    supported = FigureCanvasAgg(Figure()).get_supported_filetypes()
    suffix = os.path.splitext(path)[1].lower().lstrip('.')
    if suffix not in supported:
        known = ', '.join(f'.{name}' for name in sorted(supported))
        got = f'.{suffix}' if suffix else 'no suffix'
        raise ConfigError(f'--plot: {path}: the suffix chooses the image format, got {got}; '
                          f'use one of {known}')
    return suffix


def _check_outputs(args) -> Optional[str]:
    """Check before any work what can be checked of the outputs; return the plot's format."""
    for option, path in (('--output', args.output), ('--output-bag', args.output_bag),
                         ('--plot', args.plot)):
        if path is not None:
            _check_output_directory(option, path)
    if args.output_bag is not None:
        try:
            import rosbags  # noqa: F401 - only whether it is there
        except ImportError as error:
            raise ConfigError(f'--output-bag: {ROSBAGS_HINT}') from error
        if os.path.lexists(args.output_bag):
            raise ConfigError(f'--output-bag: {os.path.abspath(args.output_bag)}: exists '
                              'already; choose a new bag name')
    if args.plot is None:
        return None
    try:
        import matplotlib  # noqa: F401 - only whether it is there
    except ImportError as error:
        raise ConfigError(f'--plot: {MATPLOTLIB_HINT}') from error
    return _plot_format(args.plot)


# --- Outputs --------------------------------------------------------------------------------

def _effort_unit(model, joint: int) -> str:
    return 'N' if model.joints[joint].is_prismatic else 'N m'


def _speed_unit(model, joint: int) -> str:
    return 'm/s' if model.joints[joint].is_prismatic else 'rad/s'


def header_lines(recording, completed, params_file: str):
    """
    Return the lines that say where the efforts come from (atop the summary and the CSV).

    :param recording: the recording as read.
    :param completed: the recording with its derived rates.
    :param params_file: the robot file's name.
    :return: a list of one-line strings.
    """
    lines = [f'joint efforts of {params_file} along {recording.source}: {recording.samples} '
             f'samples, t = {float(recording.time[0])!r} to {float(recording.time[-1])!r} s']
    offset = _stamp_offset(recording)
    if offset:
        lines.append(f'time [s] counts from the first header stamp, {_format_ns(offset)} s')
    given = [kind for kind in ('velocity', 'acceleration')
             if getattr(recording, kind) is not None]
    if given:
        lines.append(f'{" and ".join(given)} from the input')
    lines.extend(completed.notes)
    return lines


def write_efforts_csv(path, model, recording, tau, terms, lines) -> None:
    """
    Write time, effort.<joint> and the four terms per joint as CSV (atomically).

    :param path: the file.
    :param model: the robot.
    :param recording: the recording (its time column is written) [s].
    :param tau: efforts [N m | N], shape (samples, dof).
    :param terms: the four terms [N m | N], as :func:`compute_terms` returns them.
    :param lines: header comment lines (where the numbers come from).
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
    write_csv(path, recording.time, columns, header_comments=comments)


def format_summary(model, summary: ProfileSummary, lines) -> str:
    """
    Return the summary as printed: the lines saying where the efforts come from, the table.

    :param model: the robot.
    :param summary: the numbers.
    :param lines: the lines above the table.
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
    return '\n'.join([*lines, *rows]) + '\n'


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


def _envelope(time, values):
    """Return (time, values) thinned to each bucket's minimum and maximum, in time order."""
    samples = len(values)
    if samples <= 2 * _PLOT_POINTS:
        return time, values
    per = -(-samples // _PLOT_POINTS)
    padded = np.pad(values, (0, per * _PLOT_POINTS - samples), mode='edge')
    table = padded.reshape(_PLOT_POINTS, per)
    starts = np.arange(_PLOT_POINTS) * per
    lowest = starts + np.argmin(table, axis=1)
    highest = starts + np.argmax(table, axis=1)
    rows = np.minimum(np.stack([np.minimum(lowest, highest), np.maximum(lowest, highest)],
                               axis=1).ravel(), samples - 1)
    rows = np.concatenate([[0], rows, [samples - 1]])
    return time[rows], values[rows]


def plot_profile(path, image_format: str, model, recording, tau, terms, title: str) -> None:
    """
    Draw one panel per joint: tau, its four terms and the effort limits over time.

    Long inputs are drawn as each line's minimum and maximum per bucket of samples (about
    two per pixel column), which keeps every peak. The image is written to a temporary
    sibling and renamed, so a failure leaves nothing behind.

    :param path: the image file.
    :param image_format: its format (``png``, ``svg``, ...).
    :param model: the robot.
    :param recording: the recording (its time axis) [s].
    :param tau: efforts [N m | N], shape (samples, dof).
    :param terms: the four terms [N m | N], as :func:`compute_terms` returns them.
    :param title: the figure's title.
    :raises ConfigError: if the file cannot be written.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    figure = Figure(figsize=(_PLOT_WIDTH, _PANEL_HEIGHT * model.dof + 1.1), dpi=PLOT_DPI,
                    layout='constrained')
    FigureCanvasAgg(figure)
    axes = figure.subplots(model.dof, 1, sharex=True, squeeze=False)[:, 0]
    series = {'effort': tau, **terms}
    for joint, ax in enumerate(axes):
        unit = _effort_unit(model, joint)
        # The effort first and wide, so that a term equal to it shows inside it.
        for key, label, colour in PLOT_LINES:
            ax.plot(*_envelope(recording.time, series[key][:, joint]), color=colour,
                    linewidth=_EFFORT_WIDTH if key == 'effort' else _TERM_WIDTH, label=label)
        peak = float(np.abs(tau[:, joint]).max())
        limit = float(model.effort_limits[joint])
        note = f'peak |tau| {peak:.4g} {unit}'
        if np.isfinite(limit):
            note += f', {100 * peak / limit:.0f} % of the limit {limit:g} {unit}'
            if limit <= _LIMIT_IN_VIEW * peak:
                for sign in (1.0, -1.0):
                    ax.axhline(sign * limit, color=LIMIT_COLOUR, linestyle='--',
                               linewidth=_LIMIT_WIDTH)
            else:
                note += ' (off the scale)'
        ax.text(0.005, 0.96, note, transform=ax.transAxes, ha='left', va='top', fontsize=9,
                bbox={'facecolor': 'white', 'edgecolor': 'none', 'alpha': 0.8, 'pad': 1.5})
        ax.set_ylabel(f'{model.joint_names[joint]} [{unit}]')
        ax.grid(True, color='#dddddd', linewidth=0.6)
        ax.margins(x=0.0)
    offset = _stamp_offset(recording)
    axes[-1].set_xlabel(f'time since the first stamp ({_format_ns(offset)} s) [s]' if offset
                        else 'time [s]')
    handles = [Line2D([], [], color=colour, label=label,
                      linewidth=_EFFORT_WIDTH if key == 'effort' else _TERM_WIDTH)
               for key, label, colour in PLOT_LINES]
    handles.append(Line2D([], [], color=LIMIT_COLOUR, linestyle='--', linewidth=_LIMIT_WIDTH,
                          label='effort limit'))
    figure.suptitle(title, fontsize=11)
    figure.legend(handles=handles, loc='outside lower center', ncols=len(handles),
                  frameon=False, fontsize=9)
    _write_atomically(path, lambda temporary: _save(figure, temporary, image_format))


def _save(figure, path: str, image_format: str) -> None:
    if image_format != 'png':
        figure.savefig(path, format=image_format)
        return
    # Lines and text in a few colours on white: a 256-colour palette draws the same picture in
    # a third of the bytes of RGBA.
    from PIL import Image

    figure.canvas.draw()
    image = Image.fromarray(np.asarray(figure.canvas.buffer_rgba())).convert('RGB')
    image.quantize(256, dither=Image.Dither.NONE).save(path, format='PNG', optimize=True)


def _write_atomically(path: str, write) -> None:
    directory, base = os.path.split(os.path.abspath(path))
    temporary = os.path.join(directory, f'.{base}.{uuid.uuid4().hex[:12]}.tmp')
    try:
        write(temporary)
        os.replace(temporary, path)
    except OSError as error:
        _remove_quietly(temporary)
        raise ConfigError(f'{os.path.abspath(path)}: cannot write: '
                          f'{error.strerror or error}') from error
    except BaseException:
        _remove_quietly(temporary)
        raise


def _remove_quietly(path: str) -> None:
    try:
        os.remove(path)
    except FileNotFoundError:
        pass


# --- The program ----------------------------------------------------------------------------

# The steps' times per sample, relative, for the progress bar (a 6-joint arm, 1e5 samples).
_STEP_WEIGHTS = {'deriving rates': 0.5, 'efforts': 1.0, 'terms': 1.5, 'writing the CSV': 4.0,
                 'writing the bag': 15.0, 'plotting': 2.0}


def _run(args, progress: Progress) -> int:
    model = load_model(args.params_file)
    if args.check_limits and not np.isfinite(model.effort_limits).any():
        raise ConfigError(f'--check-limits: {args.params_file} sets no effort_limit, so there '
                          'is nothing to check')
    image_format = _check_outputs(args)
    for warning in model_warnings(model):
        print(f'{PROGRAM}: warning: {warning}', file=sys.stderr)
    if not kernels_cached():
        print(f'{PROGRAM}: {COMPILING_MESSAGE}', file=sys.stderr, flush=True)
        compile_kernels()

    recording = read_recording(args.input, model.joint_names, args.topic)
    for kind in ('position', 'velocity', 'acceleration'):
        if getattr(recording, kind) is not None:
            _check_finite(recording, getattr(recording, kind), kind)
    if args.output_bag is not None:
        _check_stamps(recording)
    with_terms = args.output is not None or args.plot is not None
    derives = recording.velocity is None or recording.acceleration is None
    steps = [('deriving rates', derives), ('efforts', True), ('terms', with_terms),
             ('writing the CSV', args.output is not None),
             ('writing the bag', args.output_bag is not None), ('plotting', args.plot is not None)]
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
    summary = summarize(completed.time, tau, completed.velocity, model.effort_limits)
    lines = header_lines(recording, completed, args.params_file)
    if args.output is not None:
        step('writing the CSV', lambda: write_efforts_csv(args.output, model, completed, tau,
                                                          terms, lines))
    if args.output_bag is not None:
        step('writing the bag', lambda: write_joint_state_bag(
            args.output_bag, recording.stamps_ns, model.joint_names, completed.position,
            completed.velocity, tau, topic=OUTPUT_TOPIC))
    if args.plot is not None:
        title = (f'{os.path.basename(args.input.rstrip(os.sep))} on '
                 f'{os.path.basename(args.params_file)}')
        step('plotting', lambda: plot_profile(args.plot, image_format, model, completed, tau,
                                              terms, title))
    progress.clear()
    sys.stdout.write(format_summary(model, summary, lines))
    sys.stdout.flush()
    if args.check_limits:
        found = exceedances(tau, model.effort_limits)
        for exceedance in found:
            print(f'{PROGRAM}: {exceedance_line(model, completed, tau, exceedance)}',
                  file=sys.stderr)
        if found:
            return EXIT_LIMIT_EXCEEDED
    return 0


def _compile_summary() -> None:
    # With the argument types of a run: a recording's time and velocity are read-only.
    time, velocity = np.arange(2.0), np.zeros((2, 1))
    time.flags.writeable = velocity.flags.writeable = False
    summarize(time, np.zeros((2, 1)), velocity, np.full(1, np.inf))


register_kernels((_summary_pass,), _compile_summary)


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
