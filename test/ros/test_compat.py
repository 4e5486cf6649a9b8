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
