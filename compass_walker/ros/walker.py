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
The ``walker`` executable: simulator, controller and analyzer in one process.

The three nodes keep their names (``simulator``, ``controller``,
``analyzer``) and talk over the same topics as separate processes; each
spins on its own thread with its own executor (see compass_walker.ros.spin for
why not rclpy's MultiThreadedExecutor).  ``--params-file`` applies to all three.
The simulator waits for two ``/walker/state`` subscribers (the controller and
the analyzer) unless ``wait_for_subscribers`` says otherwise.  SIGINT
(Ctrl-C) stops all three and exits with code 0.

    ros2 run compass_walker walker --ros-args --params-file config/uvpdw.yaml
"""

from . import spin
from .analyzer_node import AnalyzerNode
from .controller_node import ControllerNode
from .simulator_node import SimulatorNode


def main(args=None):
    """Run the three nodes in one process until SIGINT."""
    return spin.run([
        ('controller', ControllerNode),
        ('analyzer', AnalyzerNode),
        ('simulator', lambda: SimulatorNode(defaults={'wait_for_subscribers': 2})),
    ], args)
