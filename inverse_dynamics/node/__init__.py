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
The ROS 2 node: inverse_dynamics_node and what it is made of.

inverse_dynamics_node.py is the rclpy wiring; options, configuration (what its parameters
mean) and the per-message and per-trajectory steps are plain Python, tested without DDS. Only
this subpackage and inverse_dynamics.testing import rclpy and message packages.
"""
