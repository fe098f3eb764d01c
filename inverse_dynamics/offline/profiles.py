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
Effort profiles along a motion: the efforts and their terms per sample, summaries, plots.

What :mod:`inverse_dynamics.tools.torque_profile` computes, as functions: every sample's
effort tau = M(q) qdd + C(q, qd) qd + g(q) + tau_f [N m | N] from one compiled batch (the
node's RNEA, not saturated), the four terms, the per-joint summary (peak |tau| and its time,
RMS over time by the trapezoidal rule, peak |qd|, peak power |tau qd| [W]), the samples beyond
the effort limits and the plot. For a recording with efforts, also what the environment did:
the external efforts r of the node's momentum observer along the samples
(:func:`compute_external`), the residual effort - tau, and the collisions that thresholds on r
find (:func:`detect_collisions`). matplotlib is imported only to plot.
"""

from dataclasses import dataclass

from inverse_dynamics.mathematics.compilation import argument_type, register_kernels
from inverse_dynamics.mathematics.dynamics import inverse_dynamics_terms_batch, prepare
from inverse_dynamics.mathematics.model import ConfigError
from inverse_dynamics.mathematics.observer import CollisionDetector, MomentumObserver
from inverse_dynamics.offline.csv_files import available_cores, map_in_threads
from inverse_dynamics.offline.outputs import write_output
from numba import njit, types
import numpy as np


TERMS = ('inertial', 'coriolis', 'gravity', 'friction')
_BLOCK = 1 << 16  # samples per compiled call: progress updates, and writable copies stay small
# Plot: what each line is, and its colour (also read back by the tests).
PLOT_LINES = (
    ('effort', r'effort $\tau$', '#000000'),
    ('inertial', r'$M(q)\,\ddot q$', '#1f77b4'),
    ('coriolis', r'$C(q, \dot q)\,\dot q$', '#2ca02c'),
    ('gravity', r'$g(q)$', '#9467bd'),
    ('friction', r'$\tau_f(\dot q)$', '#ff7f0e'),
)
LIMIT_COLOUR = '#d62728'
# With efforts in the recording: the observer's r, its collision thresholds, and detections.
EXTERNAL_LINE = ('external', 'external $r$ (observer)', '#8c564b')
THRESHOLD_COLOUR = '#e377c2'
DETECTION_COLOUR = '#17becf'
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


def _blocks(samples: int):
    for first in range(0, samples, _BLOCK):
        yield slice(first, min(first + _BLOCK, samples))


def _rows_of(values, rows) -> np.ndarray:
    # The kernels take the recording's read-only arrays as they are; a copy only if strided.
    return np.ascontiguousarray(values[rows])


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
        qd = _rows_of(recording.velocity, rows)
        prepared.inverse_dynamics_batch_into(
            _rows_of(recording.position, rows), qd, _rows_of(recording.acceleration, rows),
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
            model, *(_rows_of(values, rows) for values in (
                recording.position, recording.velocity, recording.acceleration)))
        for name in TERMS:
            terms[name][rows] = values[name]
        return rows

    for rows in map_in_threads(block, _blocks(recording.samples), available_cores()):
        if progress is not None:
            progress.show('terms', rows.stop / recording.samples)
    return terms


@dataclass(frozen=True, eq=False)
class ExternalEfforts:
    """
    The observer's external efforts along a recording (arrays of shape (samples, dof)).

    ``torques``: r [N m | N] at each sample; ``residual``: the measured effort minus tau;
    ``restarts``: (row, reason) where a stamp fault started the observer over; ``gain``: K
    [1/s] per joint; ``time``: the recording's sample times [s].
    """

    time: np.ndarray
    torques: np.ndarray
    residual: np.ndarray
    restarts: tuple
    gain: np.ndarray


def compute_external(model, recording, tau, gain, max_gap: float = 0.0) -> ExternalEfforts:
    """
    Return what the environment did along a recording with efforts: r and the residual.

    r comes from the node's observer (:class:`~inverse_dynamics.mathematics.observer.
    MomentumObserver`, the same gain and stamp rules), sample by sample over the header stamps
    with the recording's velocities (given, or derived); the residual is effort - tau with the
    accelerations given or derived.

    :param model: the robot.
    :param recording: a recording with efforts, velocities and accelerations.
    :param tau: its efforts by the model [N m | N], shape (samples, dof).
    :param gain: K [1/s], one number or one per joint.
    :param max_gap: the observer's gap limit [s] (0: automatic).
    :return: an :class:`ExternalEfforts`.
    :raises ConfigError: if the estimate overflows at a sample (naming it).
    """
    observer = MomentumObserver(model, gain, max_gap)
    position, velocity, effort = (np.array(values, dtype=np.float64) for values in (
        recording.position, recording.velocity, recording.effort))
    torques = np.empty(position.shape)
    restarts = []
    stamps = recording.stamps_ns.tolist()
    for row, stamp in enumerate(stamps):
        if not observer.advance(stamp, position[row], velocity[row], effort[row]):
            raise ConfigError(f'{recording.source}: at {describe_time(recording, row)} the '
                              'external-effort estimate overflows (efforts or rates too large '
                              'for float64)')
        torques[row] = observer.external_torques
        if observer.restart is not None:
            restarts.append((row, observer.restart))
    return ExternalEfforts(time=recording.time, torques=torques, residual=effort - tau,
                           restarts=tuple(restarts), gain=observer.gain)


def detect_collisions(model, recording, torques, thresholds, hold: float):
    """
    Return the collisions that thresholds on r find along a recording, as the node finds them.

    :param model: the robot (its joint names).
    :param recording: the recording (its stamps).
    :param torques: r [N m | N], shape (samples, dof).
    :param thresholds: one per joint [N m | N], >= 0 (0: that joint never triggers).
    :param hold: [s] every joint must be within its threshold to end a collision.
    :return: a list of :class:`~inverse_dynamics.mathematics.observer.Collision` in time
        order (times [s] in the recording's ``time``); the last one's ``end`` is None if it
        lasts to the end.
    """
    detector = CollisionDetector(model.joint_names, thresholds, hold)
    offset = _stamp_offset(recording)
    found = []
    for row, stamp in enumerate(recording.stamps_ns.tolist()):
        if detector.update(stamp - offset, torques[row]) == 'started':
            found.append(detector.current)
    return found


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


def plot_profile(path, image_format: str, model, recording, tau, terms, title: str,
                 external=None, thresholds=None, collisions=()) -> None:
    """
    Draw one panel per joint: tau, its four terms and the effort limits over time.

    With ``external``, also the observer's r per joint, its collision thresholds (dashed,
    where set) and a vertical line at each collision's start, labelled with its joint.

    Long inputs are drawn as each line's minimum and maximum per bucket of samples (about
    two per pixel column), which keeps every peak. The image is written whole or not at all
    (:func:`inverse_dynamics.offline.outputs.write_output`).

    :param path: the image file.
    :param image_format: its format (``png``, ``svg``, ...).
    :param model: the robot.
    :param recording: the recording (its time axis) [s].
    :param tau: efforts [N m | N], shape (samples, dof).
    :param terms: the four terms [N m | N], as :func:`compute_terms` returns them.
    :param title: the figure's title.
    :param external: an :class:`ExternalEfforts`, or None.
    :param thresholds: the collision thresholds [N m | N] per joint, or None.
    :param collisions: the collisions found (see :func:`detect_collisions`).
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
        if external is not None:
            _plot_external(ax, recording, external, thresholds, collisions, model, joint)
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
    if external is not None:
        handles.append(Line2D([], [], color=EXTERNAL_LINE[2], linewidth=_TERM_WIDTH,
                              label=EXTERNAL_LINE[1]))
        if thresholds is not None:
            handles.append(Line2D([], [], color=THRESHOLD_COLOUR, linestyle=':',
                                  linewidth=_LIMIT_WIDTH, label='collision threshold'))
        if collisions:
            handles.append(Line2D([], [], color=DETECTION_COLOUR, linewidth=_LIMIT_WIDTH,
                                  label='collision detected'))
    figure.suptitle(title, fontsize=11)
    figure.legend(handles=handles, loc='outside lower center', ncols=min(len(handles), 6),
                  frameon=False, fontsize=9)
    write_output(path, lambda temporary: _save(figure, temporary, image_format))


def _plot_external(ax, recording, external, thresholds, collisions, model, joint):
    """Draw r, the thresholds and the collisions' starts into one joint's panel."""
    ax.plot(*_envelope(recording.time, external.torques[:, joint]), color=EXTERNAL_LINE[2],
            linewidth=_TERM_WIDTH)
    if thresholds is not None and thresholds[joint] > 0.0:
        for sign in (1.0, -1.0):
            ax.axhline(sign * thresholds[joint], color=THRESHOLD_COLOUR, linestyle=':',
                       linewidth=_LIMIT_WIDTH)
    for collision in collisions:
        ax.axvline(collision.time, color=DETECTION_COLOUR, linewidth=_LIMIT_WIDTH)
        if collision.joint == model.joint_names[joint]:
            ax.text(collision.time, 0.05, f' {collision.joint}',
                    transform=ax.get_xaxis_transform(), color=DETECTION_COLOUR, fontsize=8,
                    ha='left', va='bottom')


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


# The recording's arrays are read-only, the summary's are written.
_WRITTEN = argument_type(1, writable=True)
register_kernels('profile summary', {_summary_pass: (
    argument_type(1), argument_type(2), argument_type(2), _WRITTEN,
    argument_type(1, types.int64, writable=True), _WRITTEN, _WRITTEN, _WRITTEN)})


# --- Times in messages ----------------------------------------------------------------------

def _stamp_offset(recording) -> int:
    """Return the first header stamp [ns] for a bag (its time counts from it); 0 for a CSV."""
    return int(recording.stamps_ns[0]) - int(np.round(recording.time[0] * 1e9))


def _format_ns(stamp_ns: int) -> str:
    seconds, nanoseconds = divmod(int(stamp_ns), 1_000_000_000)
    return f'{seconds}.{nanoseconds:09d}'


def time_text(recording, row: int) -> str:
    """
    Return the time of a sample [s] as text, exactly and without float round-off.

    :param recording: the recording.
    :param row: the sample (negative counts from the end).
    :return: a CSV time as written (``0.25``), or a bag's time since its first stamp from the
        integer nanoseconds of the stamps (``0.6``, where the float says 0.6000000000000001).
    """
    if not _stamp_offset(recording):
        return repr(float(recording.time[row]))
    since = _format_ns(int(recording.stamps_ns[row]) - int(recording.stamps_ns[0]))
    return since.rstrip('0').rstrip('.')


def describe_time(recording, row: int) -> str:
    """
    Return ``t = ... s`` of a sample, with the header stamp for a bag.

    :param recording: the recording.
    :param row: the sample.
    :return: a CSV time as written (``t = 0.25 s``), or a bag's time since its first stamp and
        the stamp itself (``t = 0.25 s (stamp 1700000000.373456789 s)``), exactly.
    """
    text = f't = {time_text(recording, row)} s'
    if not _stamp_offset(recording):
        return text
    return f'{text} (stamp {_format_ns(recording.stamps_ns[row])} s)'


def _effort_unit(model, joint: int) -> str:
    return 'N' if model.joints[joint].is_prismatic else 'N m'


def _speed_unit(model, joint: int) -> str:
    return 'm/s' if model.joints[joint].is_prismatic else 'rad/s'
