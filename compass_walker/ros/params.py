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
Parameter descriptors of the nodes, and the WalkerConfig they describe.

One table (``SPECS``) gives each parameter its type, default, description
with units and range.  ``declare(node, names, runtime=..., notes=...)``
declares a node's parameters with a ParameterDescriptor each: every
parameter not listed in ``runtime`` is read-only.  ``walker_config(node)``
reads the WalkerConfig fields back (validated by WalkerConfig itself).
"""

from collections import namedtuple

from compass_walker.config import config_from_mapping, WalkerConfig
from compass_walker.controllers import LAW_NAMES, PHI_RANGE
from rcl_interfaces.msg import FloatingPointRange, IntegerRange
from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from rclpy.exceptions import ParameterUninitializedException
from rclpy.parameter import Parameter

Spec = namedtuple('Spec', 'type default description range constraints')

_DEFAULTS = {name: f.default for name, f in WalkerConfig.__dataclass_fields__.items()}
_TYPES = {
    'string': ParameterType.PARAMETER_STRING,
    'double': ParameterType.PARAMETER_DOUBLE,
    'bool': ParameterType.PARAMETER_BOOL,
    'integer': ParameterType.PARAMETER_INTEGER,
    'double_array': ParameterType.PARAMETER_DOUBLE_ARRAY,
}


def _spec(ptype, default, description, prange=None, constraints=''):
    return Spec(ptype, default, description, prange, constraints)


def _model(name, description, prange, constraints=''):
    return _spec('double', _DEFAULTS[name], description, prange, constraints)


SPECS = {
    'model': _spec(
        'string', _DEFAULTS['model'], 'walker model',
        constraints='one of flat, semicircular, virtual_flat'),
    'law': _spec(
        'string', _DEFAULTS['law'], 'control law',
        constraints='one of ' + ', '.join(LAW_NAMES)),
    'mH': _model('mH', 'hip mass (kg)', (0.0, 1000.0), '> 0'),
    'm': _model('m', 'leg mass (kg)', (0.0, 1000.0), '> 0'),
    'a': _model('a', 'foot-to-leg-mass distance (m)', (0.0, 10.0), '> 0'),
    'b': _model('b', 'hip-to-leg-mass distance (m)', (0.0, 10.0), '> 0'),
    'R': _model('R', 'foot radius (m), 0 = point/flat feet', (0.0, 10.0), '<= a + b'),
    'g': _model('g', 'gravitational acceleration (m/s^2)', (0.0, 100.0), '> 0'),
    'slope': _model('slope', 'ground inclination (rad), > 0 descends in +X', (-0.5, 0.5)),
    'phi': _model('phi', 'virtual slope angle of VPDW (rad)', PHI_RANGE),
    'mu': _model('mu', 'CTR torque ratio u1/u2 (law ctr only)', (0.0, 100.0)),
    'max_ankle_torque': _model(
        'max_ankle_torque', 'saturation of |u1| (N m), 0 = no limit', None, '>= 0, finite'),
    'max_hip_torque': _model(
        'max_hip_torque', 'saturation of |u2| (N m), 0 = no limit', None, '>= 0, finite'),
    'control_period': _model(
        'control_period', 'controller sample period = simulator tick, zero-order hold (s)',
        (1e-5, 0.1)),
    'lockstep': _spec(
        'bool', _DEFAULTS['lockstep'],
        'true: the simulator waits for the TorqueCommand of each tick (deterministic); '
        'false: free-running with the latest valid command'),
    'real_time_factor': _model(
        'real_time_factor', 'pacing: simulated s per wall-clock s, 0 = as fast as possible',
        (0.0, 100.0)),
    'steps': _spec(
        'integer', _DEFAULTS['steps'],
        'heel strikes to simulate, then hold until reset; 0 = unlimited', (0, 2 ** 31 - 1)),
    'initial_state': _spec(
        'double_array', None,
        'post-impact state [theta1, theta2, dtheta1, dtheta2] (rad, rad/s) at t = 0; '
        'unset = the limit cycle of the configured gait', None, '4 finite numbers'),
    'lockstep_timeout': _spec(
        'double', 1.0,
        'lockstep: wall-clock seconds without the awaited TorqueCommand before warning and '
        're-publishing the state; free-running: longest wait for the first command (s)',
        (0.01, 3600.0)),
    'wait_for_subscribers': _spec(
        'integer', 1,
        'matched /walker/state subscriptions to wait for before the first state '
        '(lockstep also waits for a /controller/torque publisher)', (0, 100)),
    'wait_for_publishers': _spec(
        'bool', True,
        'subscribe to /walker/state only once /controller/torque and /walker/heel_strike '
        'have a publisher, so that a simulator waiting for this subscriber starts the run '
        'when this node hears every stream'),
    'drain_timeout': _spec(
        'double', 5.0,
        'after SIGINT/SIGTERM, the longest time spent writing the messages already received '
        '(s)', (0.0, 3600.0)),
    'output': _spec(
        'string', '',
        'bag directory to create (must not exist); empty = compass_walker_<date-time> in the '
        'working directory'),
    'storage': _spec('string', 'mcap', 'bag storage', constraints='mcap or sqlite3'),
    'version': _spec(
        'integer', 0, 'rosbag2 format version; 0 = the storage default (mcap 9, sqlite3 8)',
        (0, 9), '0, 8 or 9'),
}

_SIMULATOR_ONLY = ('lockstep', 'real_time_factor', 'steps', 'initial_state')
CONFIG_NAMES = tuple(n for n in SPECS if n in _DEFAULTS and n not in _SIMULATOR_ONLY)
"""WalkerConfig fields every node declares: model, law, physical and control parameters."""

SIMULATOR_NAMES = CONFIG_NAMES + (
    'lockstep', 'real_time_factor', 'steps', 'initial_state', 'lockstep_timeout',
    'wait_for_subscribers')
RECORDER_NAMES = ('output', 'storage', 'version', 'wait_for_publishers', 'drain_timeout')


def descriptor(name, read_only, note=''):
    """Return the ParameterDescriptor of ``name`` (description, range, read-only)."""
    spec = SPECS[name]
    text = spec.description + (f'; {note}' if note else '')
    desc = ParameterDescriptor(
        name=name, type=_TYPES[spec.type], description=text,
        additional_constraints=spec.constraints, read_only=read_only)
    if spec.range is not None and spec.type == 'double':
        desc.floating_point_range = [FloatingPointRange(
            from_value=float(spec.range[0]), to_value=float(spec.range[1]), step=0.0)]
    elif spec.range is not None and spec.type == 'integer':
        desc.integer_range = [IntegerRange(
            from_value=int(spec.range[0]), to_value=int(spec.range[1]), step=1)]
    return desc


def declare(node, names, runtime=(), notes=None, defaults=None):
    """
    Declare ``names`` on ``node``; all but ``runtime`` ones read-only.

    ``notes`` maps a name to extra description text, ``defaults`` to another
    default value (a params file or ``-p`` still overrides it).
    """
    notes = notes or {}
    defaults = defaults or {}
    for name in names:
        spec = SPECS[name]
        desc = descriptor(name, name not in runtime, notes.get(name, ''))
        default = defaults.get(name, spec.default)
        if default is None:  # typed, no value (an empty array has no ROS type)
            node.declare_parameter(name, Parameter.Type.DOUBLE_ARRAY, desc)
        else:
            node.declare_parameter(name, default, desc)


def values(node, names):
    """Return ``{name: value}`` of the parameters that have a value."""
    out = {}
    for name in names:
        try:
            value = node.get_parameter(name).value
        except ParameterUninitializedException:
            continue
        if value is not None:
            out[name] = list(value) if SPECS[name].type == 'double_array' else value
    return out


def walker_config(node, names):
    """Return the WalkerConfig of the node's parameters; ValueError names a bad one."""
    return config_from_mapping(values(node, names))
