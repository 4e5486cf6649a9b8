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

"""launch/walker.launch.py: syntax everywhere; its description where `launch` exists."""

import importlib.util

import pytest
from ros_harness import REPO

LAUNCH_FILE = REPO / 'launch' / 'walker.launch.py'


def test_launch_file_compiles():
    compile(LAUNCH_FILE.read_text(), str(LAUNCH_FILE), 'exec')


def test_generate_launch_description():
    # Not `importorskip('launch')`: run from the repo root, the launch/ folder
    # itself imports as a namespace package when the real one is absent.
    pytest.importorskip('launch_ros', reason='launch_ros is not installed (no wheel here)')
    from launch.actions import DeclareLaunchArgument, OpaqueFunction
    from launch.launch_description import LaunchDescription

    spec = importlib.util.spec_from_file_location('walker_launch', LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    description = module.generate_launch_description()
    assert isinstance(description, LaunchDescription)
    args = [e for e in description.entities if isinstance(e, DeclareLaunchArgument)]
    assert [a.name for a in args] == ['params_file', 'namespace', 'use_sim_time', 'rviz', 'record',
                                      'publish_clock']
    assert all(a.default_value is not None for a in args)
    # the nodes come from suite_plan (tested without launch in test/test_launch.py)
    assert [type(e) for e in description.entities[len(args):]] == [OpaqueFunction]
