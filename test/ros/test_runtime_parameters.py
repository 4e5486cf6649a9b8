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
Runtime parameters of the controller node, set through its parameter services.

``phi`` goes from 0.01 to 0.02 during step 0 (the simulator paused for it,
so the step is known): the change applies at the next heel strike and the
gait converges to the phi = 0.02 limit cycle.  Bad values are rejected with
their reason, the old values stay, and the run goes on unharmed.
"""

import math

import compass_walker
from compass_walker.topics import GAIT_FAILURE, GAIT_METRICS, WALKER_STATE
from std_srvs.srv import Trigger
from walker_suite import call_service, Collector, config, limit_cycle_errors
from walker_suite import max_relative_difference, run_with_change, SAME_RUN_RTOL
from walker_suite import SAMPLING_BOUND, spin_for, start_suite, wait_for_metrics

DT = 0.004
STEPS = 18
CONVERGED = 12  # steps after the change from which the phi = 0.02 gait is within the bound


def _rejected(result, name, *fragments):
    successful, reason = result[name]
    assert not successful, result
    for fragment in fragments:
        assert fragment in reason, (fragment, reason)
    return reason


def test_phi_change_mid_run_converges_and_bad_values_are_rejected(
        start_node, ros_node, param_client):
    collector = Collector(ros_node, GAIT_METRICS.name, GAIT_FAILURE.name, WALKER_STATE.name)
    procs = start_suite(start_node, {'control_period': DT, 'steps': STEPS}, own_subscribers=1,
                        collector=collector, ros_node=ros_node)
    params = param_client('controller', timeout=20)
    ros_node.spin_until(lambda: collector[WALKER_STATE.name], 30, 'the first state')
    assert call_service(ros_node, Trigger, '/simulator/pause').success
    spin_for(ros_node, 0.2)
    paused_at = collector[WALKER_STATE.name][-1].header.stamp
    during_step = collector[WALKER_STATE.name][-1].step_index

    assert params.set_values(phi=0.02) == {'phi': (True, '')}
    reasons = [
        _rejected(params.set_values(phi=0.5), 'phi', 'phi', '-0.2', '0.2'),
        _rejected(params.set_values(phi=math.nan), 'phi', 'phi', 'range'),
        _rejected(params.set_values(law='foo'), 'law', 'law', 'uvpdw', 'passive', "'foo'"),
        _rejected(params.set_values(mH=3.0), 'mH', 'mH', 'read-only'),
        _rejected(params.set_values(mu=-1.0), 'mu', 'mu', '100'),
        _rejected(params.set_values(max_hip_torque=-1.0), 'max_hip_torque',
                  'max_hip_torque', '>= 0'),
        _rejected(params.set_values(law='ctr'), 'law', 'ankle'),  # ctr needs an ankle motor
    ]
    print('rejection reasons:', *reasons, sep='\n  ')
    assert params.get('phi', 'law', 'mH', 'mu', 'max_hip_torque') == {
        'phi': 0.02, 'law': 'uvpdw', 'mH': 10.0, 'mu': 0.0, 'max_hip_torque': 0.0}
    # paused: no state after the one of the pause
    assert collector[WALKER_STATE.name][-1].header.stamp == paused_at
    assert call_service(ros_node, Trigger, '/simulator/resume').success

    ours = wait_for_metrics(ros_node, collector, STEPS, procs)
    assert not collector[GAIT_FAILURE.name]
    assert [m['step_index'] for m in ours] == list(range(STEPS))
    applied = procs['controller'].wait_for_log(
        r'heel strike: step (\d+) \(t = [\d.]+ s\) runs with phi = 0\.02')
    assert int(applied.group(1)) == during_step + 1
    assert 'phi = 0.02 accepted; takes effect at the next heel strike' in procs[
        'controller'].log()

    # exactly the in-process run with the same change in the same step
    reference = run_with_change(config(DT), STEPS, {'phi': 0.02}, during_step)
    worst = max_relative_difference(ours, reference)
    assert worst[0] <= SAME_RUN_RTOL, worst

    # the steps before ran the phi = 0.01 gait, the late ones the phi = 0.02 one
    before = compass_walker.find_limit_cycle(*config(DT).build())
    after = compass_walker.find_limit_cycle(*config(DT, phi=0.02).build())
    late = [m for m in ours if m['step_index'] >= during_step + 1 + CONVERGED]
    assert len(late) >= 3
    errors = limit_cycle_errors(late, after)
    print('late steps vs the phi = 0.02 limit cycle:', {k: max(v) for k, v in errors.items()})
    assert max(max(v) for v in errors.values()) <= SAMPLING_BOUND * DT, errors
    early = limit_cycle_errors(ours[:during_step + 1], before)
    assert max(max(v) for v in early.values()) <= SAMPLING_BOUND * DT, early
    # the two gaits are far apart compared with that bound
    assert abs(after.period - before.period) > 0.05 * before.period
    assert abs(after.speed - before.speed) > 0.05 * before.speed
