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
tf2_msgs/TFMessage between two processes: a real tf2_msgs, or the dev env's shim.

The dev environment builds ``tf2_msgs`` from the definition rosbags ships
(tools/ros/tf2_shim.py); the type hash on the wire must be the one rosbags
computes for the real package, so the shim interoperates with a real tf2.
"""

import sys

from compass_walker.ros import compat
from ros_harness import HERE

PEER = HERE / '_echo_peer.py'


def _transform(parent, child, x, z, qy, qw):
    from geometry_msgs.msg import TransformStamped

    t = TransformStamped()
    t.header.frame_id = parent
    t.header.stamp.sec, t.header.stamp.nanosec = 7, 250_000_000
    t.child_frame_id = child
    t.transform.translation.x, t.transform.translation.z = x, z
    t.transform.rotation.y, t.transform.rotation.w = qy, qw
    return t


def test_tf_message_round_trip_between_processes(start_process, ros_node):
    from rosbags.typesys import get_typestore, Stores
    from tf2_msgs.msg import TFMessage

    peer = start_process('tf_peer', [sys.executable, PEER, '--tf', '--ros-args',
                                     '-r', '__node:=tf_peer'])
    peer.wait_for_log('READY', timeout=30)
    received = []
    ros_node.node.create_subscription(TFMessage, 'tf_out', received.append, 10)
    pub = ros_node.node.create_publisher(TFMessage, 'tf_in', 10)
    ros_node.spin_until(lambda: pub.get_subscription_count() > 0, 20, 'the peer subscription')

    msg = TFMessage(transforms=[_transform('odom', 'base_link', 0.25, 0.95, 0.0, 1.0),
                                _transform('base_link', 'leg1', 0.0, 0.0, 0.2, 0.98)])

    def publish_and_check():
        if not received:
            pub.publish(msg)
        return bool(received)

    ros_node.spin_until(publish_and_check, 20, 'the relayed TFMessage')
    relayed = received[0].transforms
    assert [t.child_frame_id for t in relayed] == ['base_link_echo', 'leg1_echo']
    assert [t.header.frame_id for t in relayed] == ['odom', 'base_link']
    assert relayed[0].header.stamp.sec == 7 and relayed[0].header.stamp.nanosec == 250_000_000
    assert (relayed[0].transform.translation.x, relayed[0].transform.translation.z) == (0.25, 0.95)
    assert (relayed[1].transform.rotation.y, relayed[1].transform.rotation.w) == (0.2, 0.98)

    # The type on the wire is the real tf2_msgs/msg/TFMessage (same RIHS01 hash as rosbags').
    store = get_typestore(getattr(Stores, f'ROS2_{compat.distro().upper()}'))
    expected = store.hash_rihs01('tf2_msgs/msg/TFMessage')
    hashes = {compat.topic_type_hash(info)
              for info in ros_node.node.get_publishers_info_by_topic('tf_out')}
    assert hashes == ({expected} if compat.HAS_TYPE_HASHES else {None})
    assert peer.stop() == 0, peer.log()
