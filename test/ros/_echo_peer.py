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
Test-local peer node (not one of the package's nodes), run in its own process.

It subscribes to ``probe_in`` (compass_walker_msgs/WalkerState) and publishes
each message back on ``probe_out`` with ``step_index + 1`` and ``contact_x``
set to its parameter ``phi``.  ``phi`` (double, default 0.01) is validated:
values outside [0, 0.1] are rejected with a reason.  With ``--tf`` it also
relays ``tf_in`` (tf2_msgs/TFMessage) to ``tf_out``, each child frame renamed
``<child>_echo``.  It spins with the package's ``spin.run`` (SIGINT/SIGTERM: exit 0).

    python _echo_peer.py [--tf] [--ros-args ...]
"""

import sys

from compass_walker.ros import spin
import compass_walker_msgs.msg
import rcl_interfaces.msg
from rclpy.node import Node

WalkerState = compass_walker_msgs.msg.WalkerState
SetParametersResult = rcl_interfaces.msg.SetParametersResult

PHI_MAX = 0.1


class EchoPeer(Node):

    def __init__(self, relay_tf=False):
        super().__init__('echo_peer')
        self.declare_parameter('phi', 0.01)
        self.add_on_set_parameters_callback(self._validate)
        self.pub = self.create_publisher(WalkerState, 'probe_out', 10)
        self.sub = self.create_subscription(WalkerState, 'probe_in', self._echo, 10)
        if relay_tf:
            from tf2_msgs.msg import TFMessage
            self.tf_pub = self.create_publisher(TFMessage, 'tf_out', 10)
            self.tf_sub = self.create_subscription(TFMessage, 'tf_in', self._relay_tf, 10)
        self.get_logger().info('READY')

    def _validate(self, params):
        for p in params:
            if p.name == 'phi' and not 0.0 <= p.value <= PHI_MAX:
                return SetParametersResult(
                    successful=False, reason=f'phi must be in [0, {PHI_MAX}] rad, got {p.value}')
        return SetParametersResult(successful=True)

    def _echo(self, msg):
        msg.step_index += 1
        msg.contact_x = self.get_parameter('phi').value
        self.pub.publish(msg)

    def _relay_tf(self, msg):
        for transform in msg.transforms:
            transform.child_frame_id += '_echo'
        self.tf_pub.publish(msg)


def main(argv):
    relay_tf = '--tf' in argv
    args = [a for a in argv if a != '--tf']
    return spin.run([('echo_peer', lambda: EchoPeer(relay_tf))], args)


if __name__ == '__main__':
    sys.exit(main(sys.argv))
