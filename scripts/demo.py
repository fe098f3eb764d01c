#!/usr/bin/env python3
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
Demo: run inverse_dynamics_node on the seed robot and show the torques it publishes.

Starts the node with config/seed_robot.yaml, publishes a short JointState trajectory with the
seed document's constant accelerations that passes through the seed state at t = 0, prints
each joint_torques message as ``ros2 topic echo`` would, then a summary comparing the torques at
t = 0 with the document's printed tau, and stops the node with SIGINT. ``make demo`` runs it.
Until the node answers, its log is shown as it comes (``node: ...``: after an install without
``inverse_dynamics_node --precompile``, its first start compiles for some 10 s and says so), and
a line every few seconds says that the demo is still waiting.
"""

import argparse
import os
from pathlib import Path
import signal
import subprocess
import sys
import threading
import time

import rclpy
from sensor_msgs.msg import JointState
import yaml

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'seed_robot.yaml'
JOINTS = [f'joint{index}' for index in range(1, 7)]
# The seed document's state and printed torques (the tests read the same file).
_SEED_CASE = yaml.safe_load((ROOT / 'test' / 'seed_case.yaml').read_text())
SEED_Q = _SEED_CASE['position']
SEED_QD = _SEED_CASE['velocity']
SEED_QDD = _SEED_CASE['acceleration']
SEED_TAU = _SEED_CASE['printed']['tau']
PERIOD = 0.05
STEPS = range(-5, 6)
WAITING_LINE_EVERY = 5.0  # [s] of silence while waiting for the node


def _node_command(namespace):
    script = Path(sys.executable).with_name('inverse_dynamics_node')
    program = ([str(script)] if script.exists()
               else [sys.executable, '-m', 'inverse_dynamics.node.inverse_dynamics_node'])
    remaps = []
    for topic in ('joint_states', 'joint_torques', 'effort_commands'):
        remaps += ['-r', f'{topic}:={namespace.rstrip("/")}/{topic}'] if namespace else []
    return program + ['--ros-args', '--params-file', str(CONFIG)] + remaps


def _state(t):
    """Return q, qd at time t [s] of q(t) = q0 + qd0 t + qdd0 t^2 / 2."""
    q = [q0 + v0 * t + 0.5 * a0 * t * t for q0, v0, a0 in zip(SEED_Q, SEED_QD, SEED_QDD)]
    qd = [v0 + a0 * t for v0, a0 in zip(SEED_QD, SEED_QDD)]
    return q, qd


def _message(state, stamp_ns):
    """Return the JointState of (q, qd) stamped stamp_ns [ns]."""
    message = JointState()
    message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp_ns, 10 ** 9)
    message.name = JOINTS
    message.position, message.velocity = state
    return message


class NodeLog:
    """The node's output: kept for the end, and shown as it comes until the node is up."""

    def __init__(self, stream):
        self.lines = []
        self.showing = True
        self.last_shown = time.monotonic()
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._read, args=(stream,), daemon=True)
        self._thread.start()

    def _read(self, stream):
        for line in stream:
            with self._lock:
                self.lines.append(line)
                if self.showing:
                    print(f'  node: {line.rstrip()}', flush=True)
                    self.last_shown = time.monotonic()

    def quiet(self):
        """Stop showing the node's lines (they stay in :attr:`lines`)."""
        with self._lock:
            self.showing = False

    def still_waiting(self, started, what):
        """Say that the demo still waits, when nothing was shown for a while."""
        with self._lock:
            if self.showing and time.monotonic() - self.last_shown >= WAITING_LINE_EVERY:
                print(f'  ... still waiting for the node to {what} '
                      f'({time.monotonic() - started:.0f} s)', flush=True)
                self.last_shown = time.monotonic()

    def text(self):
        """Return everything the node wrote, once it has exited."""
        self._thread.join(timeout=5.0)
        with self._lock:
            return ''.join(self.lines)


def _wait_for(node, condition, timeout, log=None, what=''):
    started = time.monotonic()
    deadline = started + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        rclpy.spin_once(node, timeout_sec=0.05)
        if log is not None:
            log.still_waiting(started, what)
    return False


def _echo(message):
    stamp = message.header.stamp
    print('header:')
    print(f'  stamp: {{sec: {stamp.sec}, nanosec: {stamp.nanosec}}}')
    print(f'name: [{", ".join(message.name)}]')
    print('effort: [' + ', '.join(f'{value:.4f}' for value in message.effort) + ']')
    print('---')


def main(argv=None):
    """Run the demo; return the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--namespace', default='',
                        help='namespace for the topics of the demo and its node (default: none)')
    namespace = parser.parse_args(argv).namespace
    # DDS discovery stays on this machine unless the caller chose otherwise; rcl reads these
    # when the context is initialised, and the node process inherits them.
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', '58')
    print(f'Starting inverse_dynamics_node with {CONFIG.relative_to(ROOT)} '
          f'(ROS_DOMAIN_ID={os.environ["ROS_DOMAIN_ID"]}, discovery '
          f'{os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"]}) ...', flush=True)
    node_process = subprocess.Popen(_node_command(namespace), stdout=subprocess.PIPE,
                                    stderr=subprocess.STDOUT, text=True)
    log = NodeLog(node_process.stdout)
    code = 1
    try:
        rclpy.init()
        node = rclpy.create_node('inverse_dynamics_demo', namespace=namespace or None)
        received = {}

        def on_torques(message):
            received.setdefault((message.header.stamp.sec, message.header.stamp.nanosec),
                                message)

        subscription = node.create_subscription(JointState, 'joint_torques', on_torques, 10)
        publisher = node.create_publisher(JointState, 'joint_states', 10)
        try:
            code = _drive(node, publisher, subscription, received, log)
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown()
        log.quiet()
        node_process.send_signal(signal.SIGINT)
        try:
            node_process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            node_process.kill()
            node_process.wait()
    print(f'Stopped the node (exit code {node_process.returncode}).')
    if code != 0 or node_process.returncode != 0:
        print('Node output:\n' + log.text(), file=sys.stderr)
    return code or node_process.returncode


def _drive(node, publisher, subscription, received, log):
    """Publish the trajectory, echo the torques; return 0 if all came back and tau matches."""
    if not _wait_for(node, lambda: publisher.get_subscription_count() > 0
                     and subscription.get_publisher_count() > 0, 60.0, log, 'come up'):
        print('The node did not come up within 60 s.', file=sys.stderr)
        return 1
    # Discovery matches each side on its own schedule: resend a first message until the node
    # answers it. It is stamped 1 s before the trajectory, so differentiation restarts there.
    base = node.get_clock().now().nanoseconds
    hello = _message(_state(STEPS[0] * PERIOD), base - 10 ** 9)
    stamp = divmod(base - 10 ** 9, 10 ** 9)
    deadline = time.monotonic() + 60.0
    started = time.monotonic()
    while stamp not in received and time.monotonic() < deadline:
        publisher.publish(hello)
        _wait_for(node, lambda: stamp in received, 0.2)
        log.still_waiting(started, 'answer')
    if stamp not in received:
        print('The node did not answer within 60 s.', file=sys.stderr)
        return 1
    log.quiet()
    print(f'Node is up. Publishing {len(STEPS)} JointState messages at {1 / PERIOD:.0f} Hz '
          f'on {publisher.topic_name}: q(t) = q0 + qd0 t + qdd0 t^2/2, which passes through the '
          'seed state at t = 0.\nThe node differentiates the velocities to get accelerations '
          '(zero for the first message, which has no predecessor).\n', flush=True)
    sent = []
    for step in STEPS:
        t = step * PERIOD
        stamp_ns = base + round((step - STEPS[0]) * PERIOD * 1e9)
        publisher.publish(_message(_state(t), stamp_ns))
        sent.append((step, divmod(stamp_ns, 10 ** 9)))
        _wait_for(node, lambda: divmod(stamp_ns, 10 ** 9) in received, 2.0)
        if divmod(stamp_ns, 10 ** 9) in received:
            print(f'# t = {t:+.2f} s' + ('  <- the seed state' if step == 0 else ''))
            _echo(received[divmod(stamp_ns, 10 ** 9)])
        time.sleep(PERIOD / 2)
    answered = sum(1 for _, stamp in sent if stamp in received)
    at_seed = received.get(dict(sent)[0])
    if at_seed is None:
        print(f'Received {answered}/{len(sent)} torque messages; none for t = 0.')
        return 1
    error = max(abs(value - printed) for value, printed in zip(at_seed.effort, SEED_TAU))
    print(f'Summary: {answered}/{len(sent)} torque messages received. At the seed state '
          f'(t = 0) tau = [{", ".join(f"{value:.4f}" for value in at_seed.effort)}] N m / N; '
          f'the seed document prints [{", ".join(f"{value:.4f}" for value in SEED_TAU)}] '
          f'(largest difference {error:.1e}).')
    return 0 if answered == len(sent) and error < 5e-5 else 1


if __name__ == '__main__':
    sys.exit(main())
