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

"""compass_walker.ros.compat on the distribution the session runs on."""

import os
import time

from compass_walker.ros import compat
import pytest


def test_distro_agrees_with_the_imported_rclpy():
    name = compat.distro()
    assert name in compat.RCLPY_MAJOR
    assert int(compat.rclpy_version().split('.')[0]) == compat.RCLPY_MAJOR[name]
    if os.environ.get('ROS_DISTRO'):
        assert name == os.environ['ROS_DISTRO']


def test_distro_from_rclpy_alone(monkeypatch):
    expected = compat.distro()
    monkeypatch.delenv('ROS_DISTRO', raising=False)
    assert compat.distro() == expected
    monkeypatch.setenv('ROS_DISTRO', 'rolling')  # not supported: falls back on rclpy
    assert compat.distro() == expected


def test_unsupported_rclpy_is_named(monkeypatch):
    monkeypatch.delenv('ROS_DISTRO', raising=False)
    monkeypatch.setattr(compat, 'rclpy_version', lambda: '5.0.1')
    with pytest.raises(RuntimeError, match=r'rclpy 5\.0\.1; supported: humble, jazzy, kilted'):
        compat.distro()


def test_type_hashes_where_the_distro_has_them():
    assert compat.HAS_TYPE_HASHES == (compat.distro() != 'humble')


def test_events_executor_where_the_distro_has_it(monkeypatch):
    from rclpy.executors import SingleThreadedExecutor
    monkeypatch.delenv(compat.EXECUTOR_ENV, raising=False)
    events = compat.events_executor_class()
    assert (events is not None) == (compat.distro() != 'humble')
    assert compat.executor_class() is (events or SingleThreadedExecutor)
    monkeypatch.setenv(compat.EXECUTOR_ENV, 'single')
    assert compat.executor_class() is SingleThreadedExecutor


def test_executor_override_is_checked(monkeypatch):
    monkeypatch.setenv(compat.EXECUTOR_ENV, 'multi')
    with pytest.raises(RuntimeError, match=r'COMPASS_ROS_EXECUTOR must be "events" or "single"'):
        compat.executor_class()
    monkeypatch.setenv(compat.EXECUTOR_ENV, 'events')
    monkeypatch.setattr(compat, 'events_executor_class', lambda: None)
    with pytest.raises(RuntimeError, match='has no EventsExecutor'):
        compat.executor_class()


def test_events_executor_delivers_between_two_nodes():
    """A message and a steady-clock timer both reach their callbacks on the chosen executor."""
    import rclpy
    from rclpy.clock import Clock, ClockType
    from rclpy.context import Context
    from std_msgs.msg import Float64MultiArray

    context = Context()
    rclpy.init(context=context)
    try:
        executor = compat.executor_class()(context=context)
        sender = rclpy.create_node('compat_sender', context=context)
        receiver = rclpy.create_node('compat_receiver', context=context)
        got, ticks = [], []
        receiver.create_subscription(Float64MultiArray, 'compat_probe',
                                     lambda m: got.append(list(m.data)), 10)
        publisher = sender.create_publisher(Float64MultiArray, 'compat_probe', 10)
        sender.create_timer(0.01, lambda: ticks.append(1),
                            clock=Clock(clock_type=ClockType.STEADY_TIME))
        for node in (sender, receiver):
            executor.add_node(node)
        deadline = time.monotonic() + 60.0  # discovery on a loaded machine: no speed bound
        while time.monotonic() < deadline:
            if publisher.get_subscription_count():
                publisher.publish(Float64MultiArray(data=[1.0, 2.0]))
            executor.spin_once(timeout_sec=0.02)
            if got and ticks:
                break
        assert got and got[0] == [1.0, 2.0]
        assert ticks
        executor.shutdown()
        sender.destroy_node()
        receiver.destroy_node()
    finally:
        context.try_shutdown()
