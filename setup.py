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

from glob import glob

from setuptools import find_packages, setup

package_name = 'inverse_dynamics'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'benchmarks']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config',
         sorted(glob('config/*.yaml') + glob('config/*.urdf'))),
    ],
    python_requires='>=3.10',
    # rclpy and the message packages come from ROS (apt or the ros-jazzy-* wheels); they are
    # imported by the node only, so the core and the command-line tools work without them.
    install_requires=['setuptools', 'numpy', 'numba', 'PyYAML'],
    # The offline tools' libraries: bags, plots, the closed form, the identification; and the
    # physics plant's (the simulated arm, simulate_arm).
    extras_require={'offline': ['rosbags', 'matplotlib', 'sympy', 'scipy'],
                    'physics': ['mujoco']},
    zip_safe=True,
    maintainer='inverse_dynamics maintainers',
    maintainer_email='maintainers@inverse-dynamics.invalid',
    description='Inverse dynamics of a serial arm from sensor_msgs/JointState to effort commands',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'inverse_dynamics_node = inverse_dynamics.tools.cli:node_main',
            'simulate_arm = inverse_dynamics.tools.cli:simulate_arm_main',
            'compute_torques = inverse_dynamics.tools.compute_torques:main',
            'urdf_to_params = inverse_dynamics.tools.urdf_to_params:main',
            'torque_profile = inverse_dynamics.tools.torque_profile:main',
            'identify_dynamics = inverse_dynamics.tools.identify_dynamics:main',
        ],
    },
)
