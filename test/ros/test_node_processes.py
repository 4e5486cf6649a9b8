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
Each ROS node executable runs as ``ros2 run`` would start it, and stops on SIGINT.

The nodes (compass_walker.ros.*) are written in a later phase: until their
module is in the install space, each case is skipped with that reason.  Then
this is their contract: a node started from ``lib/compass_walker/<name>`` with
``--params-file config/uvpdw.yaml`` joins the graph under its name, exposes the
preset's parameters through the parameter services, and exits with code 0 on
SIGINT.
"""

import pytest
from ros_harness import PACKAGE, REPO

NODES = {
    'simulator': 'simulator_node',
    'controller': 'controller_node',
    'analyzer': 'analyzer_node',
    'walker': 'walker',
}
PRESET = REPO / 'config' / 'uvpdw.yaml'


def _module_installed(install_prefix, module):
    sites = list((install_prefix / 'lib').glob('python3*/site-packages'))
    return any((s / PACKAGE / 'ros' / f'{module}.py').is_file() for s in sites)


@pytest.mark.parametrize('executable', sorted(NODES))
def test_node_starts_exposes_parameters_and_stops_on_sigint(
        executable, install_prefix, start_node, ros_node, param_client):
    if not _module_installed(install_prefix, NODES[executable]):
        pytest.skip(f'compass_walker.ros.{NODES[executable]} is not written/installed yet')
    proc = start_node(executable, node_name=executable, params_file=PRESET)

    def in_graph():
        assert proc.running(), f'{executable} exited early:\n{proc.log()}'
        return executable in ros_node.node.get_node_names()

    ros_node.spin_until(in_graph, 30, f'node {executable} in the ROS graph')
    params = param_client(executable, timeout=20)
    values = params.get('model', 'law', 'R', 'phi')
    assert values == {'model': 'semicircular', 'law': 'uvpdw', 'R': 0.5, 'phi': 0.01}
    assert proc.stop(timeout=15) == 0, proc.log()
