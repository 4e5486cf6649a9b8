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

"""The config/ presets load through rcl's own YAML parser, as ``--params-file``."""

import math

import pytest
import ros_harness
import yaml

DOMAIN_ID = ros_harness.DOMAIN_ID
REPO = ros_harness.REPO

PRESETS = sorted((REPO / 'config').glob('*.yaml'))
EXPECTED_KEYS = {
    'model', 'law', 'mH', 'm', 'a', 'b', 'R', 'g', 'slope', 'phi', 'mu',
    'control_period', 'lockstep', 'real_time_factor', 'steps',
    'max_ankle_torque', 'max_hip_torque',
}
TYPES = {'model': str, 'law': str, 'lockstep': bool, 'steps': int}


def _load_with_rcl(path, node_name):
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context, domain_id=DOMAIN_ID,
               args=['--ros-args', '--params-file', str(path)])
    try:
        node = rclpy.create_node(node_name, context=context,
                                 automatically_declare_parameters_from_overrides=True)
        values = {name: p.value for name, p in node._parameters.items()}
        node.destroy_node()
        return values
    finally:
        context.try_shutdown()


def test_all_figure_presets_exist():
    names = {p.stem for p in PRESETS}
    assert {'uvpdw', 'ctr_mu2_5', 'ctr_mu8', 'virtual_flat', 'passive_slope'} <= names


@pytest.mark.parametrize('path', PRESETS, ids=[p.stem for p in PRESETS])
@pytest.mark.parametrize('node_name', ['simulator', 'controller', 'analyzer'])
def test_preset_applies_to_every_node(path, node_name):
    values = _load_with_rcl(path, node_name)
    raw = yaml.safe_load(path.read_text())['/**']['ros__parameters']
    assert EXPECTED_KEYS <= set(values), sorted(EXPECTED_KEYS - set(values))
    for key in EXPECTED_KEYS:
        want_type = TYPES.get(key, float)
        assert type(values[key]) is want_type, (key, values[key])
        assert values[key] == raw[key]
    assert values['mH'] == 10.0 and values['m'] == 5.0
    assert values['a'] == 0.5 and values['b'] == 0.5 and values['g'] == 9.81
    assert values['control_period'] > 0 and math.isfinite(values['phi'])


@pytest.mark.parametrize('name, model, law, R, phi, mu, slope', [
    ('uvpdw', 'semicircular', 'uvpdw', 0.5, 0.01, None, 0.0),
    ('ctr_mu2_5', 'flat', 'ctr', 0.0, 0.02, 2.5, 0.0),
    ('ctr_mu8', 'flat', 'ctr', 0.0, 0.02, 8.0, 0.0),
    ('virtual_flat', 'virtual_flat', 'virtual_ankle', 0.5, 0.01, None, 0.0),
    ('passive_slope', 'flat', 'passive', 0.0, None, None, 0.0525),
])
def test_preset_matches_the_paper(name, model, law, R, phi, mu, slope):
    values = _load_with_rcl(REPO / 'config' / f'{name}.yaml', 'check')
    assert (values['model'], values['law'], values['R'], values['slope']) == (model, law, R, slope)
    if phi is not None:
        assert values['phi'] == phi
    if mu is not None:
        assert values['mu'] == mu
