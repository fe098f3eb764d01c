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
Offline benchmark: torque_profile from a CSV file and from a bag to its summary.

The seed robot (6 joints) and inputs written here: a CSV file of ``samples`` samples at 1 kHz
written with ``recording.write_csv`` at full precision, once as a plan (position, velocity and
acceleration given) and once as a recording (positions only, the rates derived), and an MCAP bag
of ``messages`` ``sensor_msgs/JointState`` (position and velocity, the acceleration derived).
``torque_profile``'s ``main()`` runs in this process, so interpreter start-up and imports are
not counted (the console script's figure, start-up included, is printed too). The bag's time is
compared with rosbags' own reader iterating over and deserializing the same messages, in
interleaved rounds; medians are reported. Targets: >= 500 000 samples/s from the planned CSV to
the summary, and <= 1.5 times the reader's time for the bag.

Run: ``python benchmarks/bench_offline.py [--samples N] [--messages N] [--rounds N]``.
"""

import argparse
import contextlib
import io
import json
import os
from pathlib import Path
import statistics
import subprocess
import sys
import tempfile
import time

from inverse_dynamics.offline.bags import JOINT_STATE_TYPE, write_joint_state_bag
from inverse_dynamics.offline.csv_files import write_csv
from inverse_dynamics.offline.profiles import compute_efforts, summarize
from inverse_dynamics.offline.recording import complete, read_recording
from inverse_dynamics.robot_files.params_file import load_model
from inverse_dynamics.tools import torque_profile
import numpy as np

SEED_FILE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'config',
                         'seed_robot.yaml')
STEP = 1e-3  # [s]
T0_NS = 1_700_000_000_000_000_000


def _trajectory(samples, joints):
    """Return time [s] and q, qd, qdd of smooth motions of every joint (sums of sines)."""
    time = np.arange(samples) * STEP
    rates = 2 * np.pi * np.linspace(0.2, 0.9, joints)  # [rad/s]
    phase = rates * time[:, None] + np.arange(joints)
    return time, (0.5 * np.sin(phase), 0.5 * rates * np.cos(phase),
                  -0.5 * rates ** 2 * np.sin(phase))


def write_inputs(directory, samples, messages):
    """
    Write the benchmark's inputs into ``directory``.

    :param directory: an existing directory.
    :param samples: samples of each CSV file.
    :param messages: JointState messages of the bag.
    :return: {'plan': CSV path, 'recording': CSV path, 'bag': bag path}.
    """
    model = load_model(SEED_FILE)
    joints = model.joint_names
    time, (q, qd, qdd) = _trajectory(samples, model.dof)
    paths = {'plan': os.path.join(directory, 'plan.csv'),
             'recording': os.path.join(directory, 'recording.csv'),
             'bag': os.path.join(directory, 'joint_states')}
    columns = {f'position.{joint}': q[:, k] for k, joint in enumerate(joints)}
    write_csv(paths['recording'], time, columns)
    columns.update((f'velocity.{joint}', qd[:, k]) for k, joint in enumerate(joints))
    columns.update((f'acceleration.{joint}', qdd[:, k]) for k, joint in enumerate(joints))
    write_csv(paths['plan'], time, columns)
    time, (q, qd, _) = _trajectory(messages, model.dof)
    stamps = T0_NS + np.round(time * 1e9).astype(np.int64)
    write_joint_state_bag(paths['bag'], stamps, joints, q, qd, topic='/joint_states')
    return paths


def profile_seconds(path):
    """Return the wall and CPU times [s] of ``torque_profile --params-file SEED path``."""
    errors = io.StringIO()  # the seed robot's warning, every time
    started, cpu = time.perf_counter(), time.process_time()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(errors):
        code = torque_profile.main(['--params-file', SEED_FILE, path])
    elapsed = time.perf_counter() - started, time.process_time() - cpu
    if code != 0:
        raise RuntimeError(f'torque_profile failed on {path} (exit code {code}): '
                           f'{errors.getvalue()}')
    return elapsed


def reader_seconds(bag, topic='/joint_states'):
    """Return the wall and CPU times [s] rosbags needs to read and deserialize ``topic``."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import get_typestore, Stores

    started, cpu = time.perf_counter(), time.process_time()
    typestore = get_typestore(Stores.ROS2_JAZZY)
    count = 0
    with AnyReader([Path(bag).absolute()], default_typestore=typestore) as reader:
        connections = [connection for connection in reader.connections
                       if connection.topic == topic and connection.msgtype == JOINT_STATE_TYPE]
        deserialize = reader.typestore.deserialize_cdr
        for connection, _, raw in reader.messages(connections=connections):
            deserialize(raw, connection.msgtype)
            count += 1
    elapsed = time.perf_counter() - started, time.process_time() - cpu
    if not count:
        raise RuntimeError(f'{bag}: no messages on {topic}')
    return elapsed


def stage_seconds(path):
    """Return the time [s] of each step of the summary path for ``path``, called one by one."""
    model = load_model(SEED_FILE)
    marks = [time.perf_counter()]
    recording = read_recording(path, model.joint_names)
    marks.append(time.perf_counter())
    completed = complete(recording)
    marks.append(time.perf_counter())
    tau = compute_efforts(model, completed)
    marks.append(time.perf_counter())
    summarize(completed.time, tau, completed.velocity, model.effort_limits)
    marks.append(time.perf_counter())
    return dict(zip(('read', 'derive', 'efforts', 'summary'), np.diff(marks).tolist()))


def console_script_seconds(path):
    """Return the wall time [s] of the installed console script, start-up included."""
    script = os.path.join(os.path.dirname(sys.executable), 'torque_profile')
    command = [script] if os.path.exists(script) else [
        sys.executable, '-m', 'inverse_dynamics.tools.torque_profile']
    started = time.perf_counter()
    subprocess.run(command + ['--params-file', SEED_FILE, path], check=True,
                   stdout=subprocess.DEVNULL, timeout=600)
    return time.perf_counter() - started


def run(samples=1_000_000, messages=100_000, rounds=3, log=print):
    """
    Run the offline benchmark.

    :param samples: samples of each CSV file.
    :param messages: JointState messages of the bag.
    :param rounds: interleaved timing rounds (medians are reported).
    :param log: where to say what is being done.
    :return: the summary: ``profile_csv_samples_per_s`` (the planned CSV to the summary; also
        as ``profile_csv_us_per_sample``, lower is better), ``profile_bag_ratio_vs_reader``
        and the figures of :func:`format_table`.
    """
    with tempfile.TemporaryDirectory(prefix='bench_offline_') as directory:
        log(f'writing a {samples}-sample CSV file twice and a {messages}-message bag ...')
        paths = write_inputs(directory, samples, messages)
        for path in paths.values():  # loads the compiled kernels and warms the file cache
            profile_seconds(path)
        times = {key: [] for key in ('plan', 'recording', 'bag', 'reader')}
        for number in range(rounds):
            log(f'round {number + 1} of {rounds}')
            for key in ('plan', 'recording', 'bag'):
                times[key].append(profile_seconds(paths[key]))
            times['reader'].append(reader_seconds(paths['bag']))
        stages = {key: stage_seconds(paths[key]) for key in ('plan', 'recording')}
        process = console_script_seconds(paths['plan'])
    median = {key: statistics.median(wall for wall, _ in values)
              for key, values in times.items()}
    cpu = {key: statistics.median(seconds for _, seconds in values)
           for key, values in times.items()}
    summary = {
        'profile_csv_samples_per_s': samples / median['plan'],
        'profile_csv_us_per_sample': 1e6 * median['plan'] / samples,
        'profile_csv_derived_samples_per_s': samples / median['recording'],
        'profile_csv_process_samples_per_s': samples / process,
        'profile_csv_cpu_samples_per_s': samples / cpu['plan'],
        'profile_csv_derived_cpu_samples_per_s': samples / cpu['recording'],
        'profile_bag_ratio_vs_reader': median['bag'] / median['reader'],
        'profile_bag_cpu_ratio_vs_reader': cpu['bag'] / cpu['reader'],
        'profile_bag_seconds': median['bag'],
        'profile_bag_reader_seconds': median['reader'],
        'profile_samples': samples,
        'profile_bag_messages': messages,
    }
    for key, values in stages.items():
        summary.update((f'profile_csv_{key}_{stage}_seconds', seconds)
                       for stage, seconds in values.items())
    return summary


def format_table(summary):
    """
    Return the figures of :func:`run` as a readable table.

    :param summary: what :func:`run` returned.
    :return: a multi-line string.
    """
    samples = summary['profile_samples']
    lines = [f'{"torque_profile to its summary, seed robot":<46}{"samples/s":>12}'
             f'{"time [s]":>10}{"CPU samples/s":>15}']
    rows = (('CSV plan (q, qd, qdd given), main()', 'profile_csv_samples_per_s',
             'profile_csv_cpu_samples_per_s'),
            ('CSV recording (q only, rates derived), main()', 'profile_csv_derived_samples_per_s',
             'profile_csv_derived_cpu_samples_per_s'),
            ('CSV plan, console script with start-up', 'profile_csv_process_samples_per_s', None))
    for label, key, cpu in rows:
        lines.append(f'{label:<46}{summary[key]:>12,.0f}{samples / summary[key]:>10.3f}'
                     + (f'{summary[cpu]:>15,.0f}' if cpu else ''))
    for kind in ('plan', 'recording'):
        stages = ', '.join(f'{stage} {summary[f"profile_csv_{kind}_{stage}_seconds"]:.3f}'
                           for stage in ('read', 'derive', 'efforts', 'summary'))
        lines.append(f'  {kind} steps [s]: {stages}')
    lines.append(f'bag of {summary["profile_bag_messages"]} JointState (MCAP): torque_profile '
                 f'{summary["profile_bag_seconds"]:.3f} s, rosbags reading and deserializing '
                 f'alone {summary["profile_bag_reader_seconds"]:.3f} s, ratio '
                 f'{summary["profile_bag_ratio_vs_reader"]:.2f} (CPU time: '
                 f'{summary["profile_bag_cpu_ratio_vs_reader"]:.2f})')
    return '\n'.join(lines)


def main(argv=None):
    """
    Run the benchmark; print the table and the OFFLINE_JSON line.

    :param argv: command-line arguments (default: ``sys.argv[1:]``).
    :return: the process exit code.
    """
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--samples', type=int, default=1_000_000)
    parser.add_argument('--messages', type=int, default=100_000)
    parser.add_argument('--rounds', type=int, default=3)
    arguments = parser.parse_args(argv)
    print(f'load average at the start: {" ".join(f"{value:.2f}" for value in os.getloadavg())}',
          flush=True)
    summary = run(arguments.samples, arguments.messages, arguments.rounds,
                  log=lambda line: print(line, flush=True))
    print(format_table(summary))
    print(f'load average at the end: {" ".join(f"{value:.2f}" for value in os.getloadavg())}')
    headline = {key: summary[key] for key in ('profile_csv_samples_per_s',
                                              'profile_bag_ratio_vs_reader')}
    print('OFFLINE_JSON ' + json.dumps(headline, sort_keys=True))
    return 0


if __name__ == '__main__':
    sys.exit(main())
