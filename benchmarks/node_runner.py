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
The inverse_dynamics node spun by an executor of the benchmark's choosing.

The shipped console script picks its own executor; this runner builds the same node class from
the same command line (``--ros-args --params-file ...``) and spins it with one of
``spinning.EXECUTOR_KINDS``, so the benchmark can compare executors without editing the node.

Run: ``python benchmarks/node_runner.py --executor events_once --ros-args --params-file F``.
"""

import argparse
import sys

from inverse_dynamics.node import _parameter_files, InverseDynamicsNode
import rclpy
from spinning import EXECUTOR_KINDS
from spinning import make_executor
from spinning import spin


def main(args=None):
    """
    Run the node until SIGINT or SIGTERM.

    :param args: command-line arguments, ROS arguments included (default: ``sys.argv``).
    :return: the process exit code.
    """
    args = sys.argv if args is None else args
    rclpy.init(args=args)
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--executor', choices=EXECUTOR_KINDS, default='single')
    options = parser.parse_args(rclpy.utilities.remove_ros_args(args)[1:])
    # as the shipped main() does: a --params-file that matches nothing is an error
    node = InverseDynamicsNode(parameter_files=_parameter_files(args))
    executor = make_executor(options.executor, node.context)
    executor.add_node(node)
    try:
        spin(options.executor, executor, node.context)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
