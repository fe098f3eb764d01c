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

import sys

from inverse_dynamics.node.inverse_dynamics_node import InverseDynamicsNode
from inverse_dynamics.robot_files.params_file import parameter_file_arguments
from spinning import run_process


def main(args=None):
    """
    Run the node until SIGINT or SIGTERM.

    :param args: command-line arguments, ROS arguments included (default: ``sys.argv``).
    :return: the process exit code.
    """
    # as the shipped main() does: a --params-file that matches nothing is an error
    return run_process(__doc__.strip().splitlines()[0],
                       lambda arguments: InverseDynamicsNode(
                           parameter_files=parameter_file_arguments(arguments)), args)


if __name__ == '__main__':
    sys.exit(main())
