# Copyright 2026 compass_walker maintainers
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
Launch the compass walker simulator, controller and analyzer with one parameter file.

    ros2 launch compass_walker walker.launch.py
    ros2 launch compass_walker walker.launch.py params_file:=/path/to/ctr_mu8.yaml

The parameter file (ROS format, ``/**: ros__parameters: ...``) is passed to all
three nodes; the default is the package's ``config/uvpdw.yaml`` (Fig. 8).  The
simulator waits for two ``/walker/state`` subscribers (controller and analyzer)
before the first state, unless the file sets ``wait_for_subscribers``.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument
from launch.launch_description import LaunchDescription
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

PACKAGE = 'compass_walker'
NODES = ('simulator', 'controller', 'analyzer')


def generate_launch_description():
    """Describe the three nodes sharing the ``params_file`` launch argument."""
    default_params = os.path.join(
        get_package_share_directory(PACKAGE), 'config', 'uvpdw.yaml')
    params_file = LaunchConfiguration('params_file')

    actions = [
        DeclareLaunchArgument(
            'params_file', default_value=default_params,
            description='ROS 2 parameter YAML applied to every node'),
    ]
    for name in NODES:
        defaults = [{'wait_for_subscribers': len(NODES) - 1}] if name == 'simulator' else []
        actions.append(Node(
            package=PACKAGE,
            executable=name,
            name=name,
            output='screen',
            emulate_tty=True,
            parameters=defaults + [params_file],  # later entries win: the file overrides
        ))
    return LaunchDescription(actions)
