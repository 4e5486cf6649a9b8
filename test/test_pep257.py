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
ament_pep257 (docstring style) over the ROS layer of the package.

Skipped where ament_pep257 is not installed (a plain pip environment); the
files checked are those of test_flake8.py.
"""

from ament_scope import ros_layer_paths
import pytest

# Module level, so that the ament pytest markers are only used where registered.
ament_main = pytest.importorskip('ament_pep257.main', reason='ament_pep257 is not installed')


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    rc = ament_main.main(argv=ros_layer_paths())
    assert rc == 0, 'Found code style errors / warnings'
