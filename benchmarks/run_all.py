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
Run every benchmark (``make bench``): compute, the node end to end, trajectories, offline tools.

Compute side by side with Pinocchio, the node vs a null relay, planned trajectories through
the node vs a trajectory relay, torque_profile vs the bag reader alone, identify_dynamics, and
the simulated arm (its step, and simulate_arm at 1 kHz with the node in the loop), and
the start-up of the node and of compute_torques with and without numba's disk cache.

Prints the machine, one table per benchmark, and as its very last line ``BENCH_JSON {...}``
with the headline figures and their targets' keys (tau_ratio_vs_pinocchio,
tau_actuated_ratio_vs_plain, tau_actuated_ratio_vs_pinocchio, mcg_ratio_vs_pinocchio,
e2e_loss_1khz, e2e_p50_ratio_vs_relay, e2e_p99_ratio_vs_relay, cpu_ratio_vs_relay,
rss_growth_mb, trajectory_p50_ratio_vs_relay, trajectory_compute_us_per_point,
profile_csv_samples_per_s, profile_bag_ratio_vs_reader, identify_seconds_20k, sim_step_us,
sim_deadline_miss_ratio, observer_us_per_step, observer_ratio_vs_tau, observer_cpu_ratio_vs_relay,
observer_p50_ratio_vs_relay, node_first_torque_cold_s,
node_first_torque_warm_s, node_rss_mb, compute_torques_cold_s, compute_torques_warm_s, ...).
Absolute times move between runs on a shared machine; the ratios, measured side by side in
one run, are the figures to compare.

Run: ``python benchmarks/run_all.py [--duration 30] [--compute-rounds 25]``.
"""

import argparse
import datetime
import importlib.metadata
import json
import os
import platform
import sys
import time

# Anything here that starts ROS stays on this machine, on this benchmark's own domain; the
# end-to-end benchmark gives each of its processes a domain id of its own as well.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['ROS_DOMAIN_ID'] = '31'

import bench_compute  # noqa: E402 - after the environment above
import bench_identify  # noqa: E402
import bench_node  # noqa: E402
import bench_offline  # noqa: E402
import bench_sim  # noqa: E402
import bench_startup  # noqa: E402
import bench_trajectory  # noqa: E402
from targets import format_targets  # noqa: E402


def _version(distribution):
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return 'not installed'


def machine():
    """
    Describe the machine and the software measured.

    :return: a dictionary of short strings.
    """
    model = platform.processor() or 'unknown'
    try:
        with open('/proc/cpuinfo') as stream:
            for line in stream:
                if line.startswith('model name'):
                    model = line.split(':', 1)[1].strip()
                    break
    except OSError:
        pass
    return {
        'date': datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC'),
        'cores': str(os.cpu_count()),
        'cpu': model,
        'load_average': ' '.join(f'{value:.2f}' for value in os.getloadavg()),
        'python': platform.python_version(),
        'numpy': _version('numpy'),
        'numba': _version('numba'),
        'pin': _version('pin'),
        'rclpy': _version('ros-jazzy-rclpy'),
        'rmw': _version('ros-jazzy-rmw-fastrtps-cpp'),
    }


def cpu_counters():
    """
    Return the machine-wide CPU time counters of ``/proc/stat`` (all cores) [clock ticks].

    :return: (busy, steal, total), or None where ``/proc/stat`` cannot be read.
    """
    try:
        with open('/proc/stat') as stream:
            fields = [int(value) for value in stream.readline().split()[1:9]]
    except (OSError, ValueError):
        return None
    user, nice, system, idle, iowait, irq, softirq, steal = fields
    return user + nice + system + irq + softirq, steal, sum(fields)


def machine_load(before, after):
    """
    Return how busy the whole machine was between two :func:`cpu_counters` readings.

    :param before: the first reading.
    :param after: the second reading.
    :return: {'busy_percent', 'steal_percent'} of all cores' time, or {} if unknown.
    """
    if before is None or after is None or after[2] == before[2]:
        return {}
    total = after[2] - before[2]
    return {'busy_percent': 100.0 * (after[0] - before[0]) / total,
            'steal_percent': 100.0 * (after[1] - before[1]) / total}


def main(argv=None):
    """
    Run every benchmark and print the tables and the BENCH_JSON line.

    :param argv: command-line arguments (default: ``sys.argv[1:]``).
    :return: the process exit code.
    """
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--compute-rounds', type=int, default=25)
    parser.add_argument('--duration', type=float, default=30.0,
                        help='measured seconds per target at 1 kHz')
    parser.add_argument('--segments', type=int, default=6,
                        help='relay/node alternations the 1 kHz time is split into')
    parser.add_argument('--sweep-duration', type=float, default=3.0)
    parser.add_argument('--executor-duration', type=float, default=5.0)
    parser.add_argument('--trajectories', type=int, default=40,
                        help='1000-point trajectories per segment and target')
    parser.add_argument('--driver-executor', choices=bench_node.EXECUTOR_KINDS,
                        default='events_once')
    parser.add_argument('--sim-duration', type=float, default=30.0,
                        help='measured seconds of simulate_arm with the node in the loop')
    parser.add_argument('--relay-executor', choices=bench_node.EXECUTOR_KINDS,
                        default='events_once',
                        help='match the executor the node uses')
    parser.add_argument('--startup-hold', type=float, default=10.0,
                        help="seconds at 1 kHz before the node's RSS is read")
    parser.add_argument('--startup-rounds', type=int, default=3,
                        help='cold/warm start-up pairs (the medians count: one late DDS '
                             'discovery does not)')
    arguments = parser.parse_args(argv)
    started = time.monotonic()
    about = machine()
    print('inverse_dynamics benchmarks')
    for key, value in about.items():
        print(f'  {key:<13}{value}')

    def log(line):
        print(line, flush=True)

    print('\n== compute, per call, side by side with Pinocchio (median of '
          f'{arguments.compute_rounds} interleaved rounds) ==', flush=True)
    counters = cpu_counters()
    compute = bench_compute.run(arguments.compute_rounds)
    compute_load = machine_load(counters, cpu_counters())
    print(bench_compute.format_table(compute))
    print('\n== end to end over DDS: the node, and with its observer on, vs the null relay ==',
          flush=True)
    counters = cpu_counters()
    node = bench_node.run(arguments.duration, arguments.segments,
                          sweep_duration=arguments.sweep_duration,
                          executor_duration=arguments.executor_duration,
                          driver_executor=arguments.driver_executor,
                          relay_executor=arguments.relay_executor, log=log)
    node_load = machine_load(counters, cpu_counters())
    print(bench_node.format_table(node))
    print('\n== trajectories over DDS: the node vs a trajectory relay ==', flush=True)
    trajectory = bench_trajectory.run(arguments.trajectories, log=log)
    print(bench_trajectory.format_table(trajectory))
    print('\n== offline: torque_profile from CSV and bags ==', flush=True)
    offline = bench_offline.run(log=log)
    print(bench_offline.format_table(offline))
    print('\n== offline: identify_dynamics, UR5, 20 000 samples ==', flush=True)
    identification = bench_identify.run()
    print(bench_identify.format_table(identification))
    print('\n== simulation: the step of the plant, simulate_arm at 1 kHz with the node ==',
          flush=True)
    simulation = bench_sim.run(arguments.sim_duration, log=log)
    print(bench_sim.format_table(simulation))
    print('\n== start-up: the node and compute_torques, cold (an empty numba cache) and warm ==',
          flush=True)
    startup = bench_startup.run(hold=arguments.startup_hold, rounds=arguments.startup_rounds,
                                log=log)
    print(bench_startup.format_table(startup))

    summary = dict(compute['summary'])
    summary.update(node['summary'])
    summary.update(trajectory['summary'])
    summary.update(offline)
    summary['identify_seconds_20k'] = identification['identify_seconds_20k']
    summary.update(simulation)
    summary.update({key: value for key, value in startup.items() if key != 'errors'})
    summary['startup_errors'] = len(startup['errors'])
    summary['machine_cores'] = os.cpu_count()
    summary['load_average_start'] = about['load_average']
    summary['load_average_end'] = ' '.join(f'{value:.2f}' for value in os.getloadavg())
    summary['bench_seconds'] = round(time.monotonic() - started, 1)
    for label, load in (('compute', compute_load), ('e2e', node_load)):
        for key, value in load.items():
            summary[f'machine_{key}_during_{label}'] = round(value, 1)
    print('\n== targets ==')
    print(format_targets(summary))
    print(f'total {summary["bench_seconds"]:.0f} s, load average at the end '
          f'{summary["load_average_end"]}')
    for label, load in (('compute', compute_load), ('end to end', node_load)):
        if load:
            print(f'whole machine during {label}: {load["busy_percent"]:.0f} % busy (all '
                  f'processes, both benchmarks included), {load["steal_percent"]:.1f} % stolen '
                  'by the hypervisor')
    print('BENCH_JSON ' + json.dumps(summary, sort_keys=True))
    return 0


if __name__ == '__main__':
    sys.exit(main())
