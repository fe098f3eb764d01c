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
The executor choices the end-to-end benchmark compares, for driver, relay and node alike.

- ``single``: ``rclpy.executors.SingleThreadedExecutor``, ``spin()``.
- ``events``: ``rclpy.experimental.EventsExecutor``, ``spin()``. In rclpy 7.1.6 (Jazzy wheels)
  this dispatches no callback at all and keeps a core busy; it is kept as a choice so the
  benchmark shows it rather than hides it.
- ``events_once``: the same EventsExecutor driven by ``spin_once(timeout_sec)`` in a loop
  (:func:`inverse_dynamics.node.inverse_dynamics_node.spin_until`, the loop the shipped node spins
  with) until the context shuts down, which does dispatch (callbacks run from C++, without the
  Python wait-set rebuild of the SingleThreadedExecutor).

rclpy is imported only when an executor is made, so the benchmark's orchestrator, which starts
no ROS itself, can read :data:`EXECUTOR_KINDS` without loading it.
"""

import argparse
import sys

EXECUTOR_KINDS = ('single', 'events', 'events_once')


def make_executor(kind, context=None):
    """
    Return a new executor of the given kind.

    :param kind: one of :data:`EXECUTOR_KINDS`.
    :param context: the rclpy context (default: the global one).
    :return: the executor.
    """
    if kind not in EXECUTOR_KINDS:
        raise ValueError(f'executor must be one of {", ".join(EXECUTOR_KINDS)}, got {kind!r}')
    if kind == 'single':
        from rclpy.executors import SingleThreadedExecutor
        return SingleThreadedExecutor(context=context)
    from rclpy.experimental import EventsExecutor
    return EventsExecutor(context=context)


def spin(kind, executor, context):
    """
    Spin ``executor`` until ``context`` shuts down (SIGINT, SIGTERM or ``try_shutdown``).

    :param kind: the kind the executor was made as.
    :param executor: the executor, with its nodes added.
    :param context: its rclpy context.
    """
    from rclpy.executors import ExternalShutdownException
    try:
        if kind == 'events_once':
            # the node's own loop, the same code
            from inverse_dynamics.node.inverse_dynamics_node import spin_until
            spin_until(executor, context)
        else:
            executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass


def run_process(description, make_node, args=None):
    """
    Run a benchmark target process: parse ``--executor``, build the node, spin until a signal.

    :param description: the command-line help text.
    :param make_node: a function of the command-line arguments that returns the node to spin.
    :param args: command-line arguments, ROS arguments included (default: ``sys.argv``).
    :return: the process exit code.
    """
    import rclpy

    args = sys.argv if args is None else args
    rclpy.init(args=args)
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument('--executor', choices=EXECUTOR_KINDS, default='single')
    options = parser.parse_args(rclpy.utilities.remove_ros_args(args)[1:])
    node = make_node(args)
    executor = make_executor(options.executor, node.context)
    executor.add_node(node)
    try:
        spin(options.executor, executor, node.context)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
