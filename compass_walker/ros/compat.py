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
What differs between the ROS 2 distributions the nodes run on, in one place.

Humble (rclpy 3.x), Jazzy (7.x) and Kilted (9.x).  Every other module of
``compass_walker.ros`` uses the API common to all three; what is not common is
decided here, from the rclpy that is imported.
"""

import os
import xml.etree.ElementTree as ET

import rclpy
import rclpy.executors
import rclpy.impl.implementation_singleton
import rclpy.signals
import rclpy.topic_endpoint_info

#: rclpy's major version in each supported distribution (rclpy's package.xml).
RCLPY_MAJOR = {'humble': 3, 'jazzy': 7, 'kilted': 9}


def rclpy_version():
    """Return the version of the imported rclpy (from its package.xml in the ament index)."""
    from ament_index_python.packages import get_package_share_directory
    path = os.path.join(get_package_share_directory('rclpy'), 'package.xml')
    return ET.parse(path).getroot().findtext('version').strip()


def distro():
    """
    Return the name of the running distribution.

    ``ROS_DISTRO`` (set by every ROS setup script) when it is set, otherwise the
    distribution whose rclpy major version is the imported one.

    :raises RuntimeError: when neither names a supported distribution.
    """
    name = os.environ.get('ROS_DISTRO', '')
    if name in RCLPY_MAJOR:
        return name
    major = int(rclpy_version().split('.')[0])
    for candidate, candidate_major in RCLPY_MAJOR.items():
        if candidate_major == major:
            return candidate
    raise RuntimeError(
        f'unsupported ROS 2 distribution: ROS_DISTRO={name!r}, rclpy {rclpy_version()}; '
        f'supported: {", ".join(RCLPY_MAJOR)}')


def init_without_signal_handlers(args, context=None):
    """
    ``rclpy.init`` without rclpy's SIGINT/SIGTERM handlers (the caller installs its own).

    Every supported rclpy takes ``signal_handler_options``; Humble's installs
    only a SIGINT handler by default, Jazzy's and Kilted's SIGINT and SIGTERM.
    """
    rclpy.init(args=args, context=context,
               signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)


#: Whether the graph reports type hashes (REP 2011; Jazzy and Kilted, not Humble).
HAS_TYPE_HASHES = hasattr(rclpy.topic_endpoint_info.TopicEndpointInfo, 'topic_type_hash')


def topic_type_hash(endpoint_info):
    """Return the ``RIHS01_<hex>`` type hash of a ``TopicEndpointInfo``, or None (Humble)."""
    return str(endpoint_info.topic_type_hash) if HAS_TYPE_HASHES else None


#: Whether a publisher takes serialized CDR bytes (``Publisher.publish(bytes)``).
PUBLISHES_SERIALIZED = hasattr(rclpy.impl.implementation_singleton.rclpy_implementation.Publisher,
                               'publish_raw')


def typestore_distro():
    """Return the rosbags typestore whose standard types are this distribution's messages."""
    return 'humble' if distro() == 'humble' else 'jazzy'  # Kilted: Jazzy's definitions


#: Environment variable that overrides the executor choice: ``events`` or ``single``.
EXECUTOR_ENV = 'COMPASS_ROS_EXECUTOR'


def events_executor_class():
    """Return rclpy's EventsExecutor (Jazzy, Kilted), or None where there is none (Humble)."""
    try:
        from rclpy.experimental.events_executor import EventsExecutor
    except ImportError:
        return None
    return EventsExecutor


def executor_class():
    """
    Return the executor class each node spins on.

    rclpy's EventsExecutor where the distribution has it: one DDS round trip of
    the lockstep pair costs about 0.38 ms with it against 1.06 ms with the
    SingleThreadedExecutor on the reference machine (README, Performance);
    elsewhere the SingleThreadedExecutor.  ``COMPASS_ROS_EXECUTOR=single``
    forces the SingleThreadedExecutor (``events``: the EventsExecutor, an error
    where there is none).

    :raises RuntimeError: for another value of COMPASS_ROS_EXECUTOR, or
        ``events`` where the distribution has no EventsExecutor.
    """
    choice = os.environ.get(EXECUTOR_ENV, '')
    if choice not in ('', 'events', 'single'):
        raise RuntimeError(f'{EXECUTOR_ENV} must be "events" or "single" (got {choice!r})')
    if choice == 'single':
        return rclpy.executors.SingleThreadedExecutor
    events = events_executor_class()
    if events is None and choice == 'events':
        raise RuntimeError(
            f'{EXECUTOR_ENV}=events, but rclpy {rclpy_version()} has no EventsExecutor')
    return events or rclpy.executors.SingleThreadedExecutor
