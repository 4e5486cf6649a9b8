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
The harness itself: start_node() runs a lib/<pkg>/<exe> script and SIGINT stops it.

Uses a stand-in prefix whose ``lib/compass_walker/echo`` is a script around the
test-local echo peer, so this works before the package's nodes exist.
"""

import os
import sys

import pytest
from ros_harness import HERE, PACKAGE, REPO


@pytest.fixture
def install_prefix(tmp_path):
    """Override: a prefix with one executable, laid out like a colcon install."""
    exe_dir = tmp_path / 'prefix' / 'lib' / PACKAGE
    exe_dir.mkdir(parents=True)
    exe = exe_dir / 'echo'
    exe.write_text(
        f'#!{sys.executable}\n'
        'import sys\n'
        f'sys.path.insert(0, {str(HERE)!r})\n'
        'from _echo_peer import main\n'
        'sys.exit(main(sys.argv))\n')
    os.chmod(exe, 0o755)
    return tmp_path / 'prefix'


def test_start_node_params_and_sigint(start_node, ros_node, param_client, ros_domain_id):
    proc = start_node('echo', node_name='renamed_echo',
                      params_file=REPO / 'config' / 'uvpdw.yaml', parameters={'phi': 0.05})
    proc.wait_for_log('READY', timeout=30)
    assert proc.cmd[1:4] == ['--ros-args', '-r', '__node:=renamed_echo']
    ros_node.spin_until(lambda: 'renamed_echo' in ros_node.node.get_node_names(), 20,
                        'renamed_echo in the graph')
    # -p on the command line wins over the params file, as with ros2 run.
    assert param_client('renamed_echo').get('phi') == {'phi': 0.05}
    assert os.environ['ROS_DOMAIN_ID'] == str(ros_domain_id)
    assert proc.stop() == 0, proc.log()
    assert not proc.running()
    assert '[renamed_echo]: READY' in proc.log()
