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
ament_copyright (copyright and license headers) over the ROS layer of the package.

Skipped where ament_copyright is not installed (a plain pip environment, and
the ROS 2 Jazzy wheels used on machines without ROS: there is no
ament_copyright wheel); the files checked are those of test_flake8.py.
"""

from ament_scope import ros_layer_paths
import pytest

# Module level, so that the ament pytest markers are only used where registered.
ament_main = pytest.importorskip('ament_copyright.main', reason='ament_copyright is not installed')


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    rc = ament_main.main(argv=ros_layer_paths())
    assert rc == 0, 'Found errors'
