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
Trajectory benchmark: a 1000-point 7-joint JointTrajectory through the node and a relay.

The node (the console script, with the Panda-like arm of ``bench_compute`` as its robot file)
answers ``joint_trajectory`` with the same message, every point's effort filled, on
``joint_trajectory_with_effort``; the *trajectory relay* republishes each trajectory unchanged
on the same topics with the same QoS, so it pays the same DDS and serialization and nothing
else. A driver process sends one trajectory at a time (a new one 20 ms after each answer) and
records the round trip, publish to answer, with one clock. Relay and node runs are interleaved
in segments (relay, node, node, relay, ...); the p50 ratio node / relay is the figure. The
driver also times :class:`~inverse_dynamics.node.trajectory_step.TrajectoryStep` on the same
message in its own process: the compute part per point (reading the points, the batch of
efforts, writing them back).

Every process gets ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and a domain id of the
benchmark's own (``bench_node.DOMAIN_IDS``).

Run: ``python benchmarks/bench_trajectory.py [--trajectories 40] [--segments 4]``.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

from bench_compute import panda_like_parameters
from bench_node import DOMAIN_IDS, READY_TIMEOUT, ros_environment, Target
import numpy as np

POINTS = 1000
BENCHMARK_DIRECTORY = os.path.dirname(os.path.abspath(__file__))


def write_robot_file(directory):
    """Write the Panda-like arm as a robot file in ``directory``; return its path."""
    from inverse_dynamics.mathematics.model import model_to_parameters
    from inverse_dynamics.offline.outputs import write_text_file
    from inverse_dynamics.robot_files.params_file import (
        format_parameter_file, model_from_node_parameters)

    model = model_from_node_parameters(panda_like_parameters(), 'panda_like')
    path = os.path.join(directory, 'panda_like.yaml')
    write_text_file(path, format_parameter_file(model_to_parameters(model)))
    return path


def make_trajectory(joint_names, points=POINTS, seed=3):
    """Return a JointTrajectory of random points with positions, velocities, accelerations."""
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    rng = np.random.default_rng(seed)
    message = JointTrajectory()
    message.joint_names = list(joint_names)
    for k in range(points):
        point = JointTrajectoryPoint()
        point.positions = rng.uniform(-2, 2, len(joint_names)).tolist()
        point.velocities = rng.uniform(-1, 1, len(joint_names)).tolist()
        point.accelerations = rng.uniform(-3, 3, len(joint_names)).tolist()
        point.time_from_start = Duration(sec=k // 100, nanosec=(k % 100) * 10_000_000)
        message.points.append(point)
    return message


def _spin(node):
    from inverse_dynamics.node.inverse_dynamics_node import spin
    try:
        spin(node)
    except KeyboardInterrupt:
        pass


def relay_main():
    """Republish every joint_trajectory unchanged: the floor the node is compared with."""
    from inverse_dynamics.node.inverse_dynamics_node import TRAJECTORY_QOS
    import rclpy
    from rclpy.node import Node
    from trajectory_msgs.msg import JointTrajectory

    rclpy.init()
    node = Node('trajectory_relay')
    publisher = node.create_publisher(JointTrajectory, 'joint_trajectory_with_effort',
                                      TRAJECTORY_QOS)
    node.create_subscription(JointTrajectory, 'joint_trajectory', publisher.publish,
                             TRAJECTORY_QOS)
    try:
        _spin(node)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def driver_main(count, ready_timeout):
    """Send ``count`` trajectories one at a time; print the round trips and the compute time."""
    import threading

    from inverse_dynamics.node.inverse_dynamics_node import TRAJECTORY_QOS
    from inverse_dynamics.node.options import NODE_OPTIONS
    from inverse_dynamics.node.trajectory_step import TrajectoryStep
    from inverse_dynamics.robot_files.params_file import model_from_node_parameters
    import rclpy
    from rclpy.node import Node
    from trajectory_msgs.msg import JointTrajectory

    parameters = panda_like_parameters()
    message = make_trajectory(parameters['joints'])
    # The compute part, in this process, on a copy of the message (it fills the efforts in).
    copy = make_trajectory(parameters['joints'])
    step = TrajectoryStep(model_from_node_parameters(parameters),
                          {option.name: option.default for option in NODE_OPTIONS})
    compute = []
    for _ in range(15):
        started = time.perf_counter()
        assert step.compute(copy) is None
        compute.append(time.perf_counter() - started)
    rclpy.init()
    node = Node('trajectory_driver')
    answered = threading.Event()
    received = {}

    def on_answer(answer):
        received[answer.header.stamp.nanosec] = time.perf_counter_ns()
        answered.set()

    publisher = node.create_publisher(JointTrajectory, 'joint_trajectory', TRAJECTORY_QOS)
    node.create_subscription(JointTrajectory, 'joint_trajectory_with_effort', on_answer,
                             TRAJECTORY_QOS)
    spinner = threading.Thread(target=_spin, args=(node,), daemon=True)
    spinner.start()
    result = {'round_trips_us': [], 'lost': 0}
    try:
        deadline = time.monotonic() + ready_timeout
        while not received and time.monotonic() < deadline:  # discovery, and the first answer
            message.header.stamp.nanosec = 0
            answered.clear()
            publisher.publish(message)
            answered.wait(0.5)
        if not received:
            raise RuntimeError('no answer from the target')
        for index in range(1, count + 1):
            message.header.stamp.nanosec = index
            answered.clear()
            sent = time.perf_counter_ns()
            publisher.publish(message)
            # Wait for this trajectory's answer: a late one to an earlier message (a second
            # discovery probe) must not count for it, or every later answer is one behind.
            deadline = time.monotonic() + 5.0
            while index not in received and time.monotonic() < deadline:
                answered.wait(max(0.0, deadline - time.monotonic()))
                answered.clear()
            if index not in received:
                result['lost'] += 1
                continue
            result['round_trips_us'].append((received[index] - sent) / 1e3)
            time.sleep(0.02)
    finally:
        rclpy.try_shutdown()
    result['compute_us_per_point'] = statistics.median(compute) / POINTS * 1e6
    print('DRIVER_JSON ' + json.dumps(result))
    return 0


def _run_driver(target, count):
    command = [sys.executable, os.path.abspath(__file__), '--role', 'driver',
               '--trajectories', str(count)]
    completed = subprocess.run(command, env=ros_environment(target.domain_id),
                               capture_output=True, text=True, timeout=READY_TIMEOUT + 300)
    for line in completed.stdout.splitlines():
        if line.startswith('DRIVER_JSON '):
            return json.loads(line[len('DRIVER_JSON '):])
    return {'error': f'driver failed ({completed.returncode}): {completed.stderr[-2000:]}'}


def run(trajectories=40, segments=4, log=print):
    """
    Run the trajectory benchmark.

    :param trajectories: trajectories per segment and target.
    :param segments: relay/node alternations.
    :param log: a function that prints progress lines.
    :return: {'node': ..., 'relay': ..., 'summary': {...}}.
    """
    with tempfile.TemporaryDirectory() as directory:
        robot = write_robot_file(directory)
        node_script = os.path.join(os.path.dirname(sys.executable), 'inverse_dynamics_node')
        commands = {
            'relay': [sys.executable, os.path.abspath(__file__), '--role', 'relay'],
            'node': [node_script, '--ros-args', '--params-file', robot],
        }
        targets = {'relay': Target('trajectory relay', commands['relay'], DOMAIN_IDS[0]),
                   'node': Target('inverse_dynamics node', commands['node'], DOMAIN_IDS[1])}
        results = {'relay': [], 'node': []}
        try:
            order = []
            for number in range(segments):
                order += ['relay', 'node'] if number % 2 == 0 else ['node', 'relay']
            for label in order:
                result = _run_driver(targets[label], trajectories)
                if 'error' in result:
                    log(f'  {label}: {result["error"]} {targets[label].output()}')
                else:
                    log(f'  {label}: p50 {np.median(result["round_trips_us"]) / 1e3:.2f} ms, '
                        f'lost {result["lost"]}')
                results[label].append(result)
        finally:
            codes = {label: target.stop() for label, target in targets.items()}
    figures = {}
    for label, runs in results.items():
        trips = [trip for run in runs if 'round_trips_us' in run for trip in run['round_trips_us']]
        figures[label] = {
            'p50_ms': float(np.percentile(trips, 50)) / 1e3 if trips else None,
            'p90_ms': float(np.percentile(trips, 90)) / 1e3 if trips else None,
            'lost': sum(run.get('lost', 0) for run in runs),
            'errors': [run['error'] for run in runs if 'error' in run],
            'exit_code': codes[label],
        }
    compute = [run['compute_us_per_point'] for run in results['node']
               if 'compute_us_per_point' in run]
    ratio = None
    if figures['node']['p50_ms'] and figures['relay']['p50_ms']:
        ratio = figures['node']['p50_ms'] / figures['relay']['p50_ms']
    summary = {
        'trajectory_p50_ratio_vs_relay': ratio,
        'trajectory_p50_ms': figures['node']['p50_ms'],
        'trajectory_relay_p50_ms': figures['relay']['p50_ms'],
        'trajectory_compute_us_per_point': statistics.median(compute) if compute else None,
        'trajectory_lost': figures['node']['lost'] + figures['relay']['lost'],
    }
    return {'figures': figures, 'summary': summary}


def format_table(report):
    """Return the trajectory results as a readable table."""
    lines = [f'{"1000-point 7-joint trajectory":<34}{"p50 [ms]":>10}{"p90 [ms]":>10}'
             f'{"lost":>6}']
    for label in ('relay', 'node'):
        figure = report['figures'][label]
        p50 = '-' if figure['p50_ms'] is None else f'{figure["p50_ms"]:.2f}'
        p90 = '-' if figure['p90_ms'] is None else f'{figure["p90_ms"]:.2f}'
        lines.append(f'  {label:<32}{p50:>10}{p90:>10}{figure["lost"]:>6}')
    summary = report['summary']
    if summary['trajectory_p50_ratio_vs_relay'] is not None:
        lines.append(f'  p50 ratio node / relay {summary["trajectory_p50_ratio_vs_relay"]:.2f}; '
                     f'compute part {summary["trajectory_compute_us_per_point"]:.2f} us per '
                     'point (read, batch of efforts, write back)')
    return '\n'.join(lines)


def main(argv=None):
    """Run a role (relay, driver) or the whole trajectory benchmark."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--role', choices=('benchmark', 'relay', 'driver'), default='benchmark')
    parser.add_argument('--trajectories', type=int, default=40)
    parser.add_argument('--segments', type=int, default=4)
    arguments = parser.parse_args(argv)
    if arguments.role == 'relay':
        return relay_main()
    if arguments.role == 'driver':
        return driver_main(arguments.trajectories, READY_TIMEOUT)
    report = run(arguments.trajectories, arguments.segments)
    print(format_table(report))
    print('TRAJECTORY_JSON ' + json.dumps(report['summary'], sort_keys=True))
    return 0


if __name__ == '__main__':
    sys.exit(main())
