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
The ``analyzer`` node: AnalyzerCore fed from the raw streams.

It subscribes to ``/walker/state``, ``/walker/applied_torque`` (the torques the
simulator held: the work of each step), ``/controller/torque`` (the law's: the
virtual gravity of each state) and ``/walker/heel_strike`` (in any order across
topics), and publishes ``/analyzer/virtual_gravity`` (one sample per state with
its command) and ``/analyzer/gait_metrics`` (one per completed step, once every
tick of it has its applied torque; logged as one line).
A state whose time is earlier than the previous one (a simulator reset)
starts a new analysis.  Joining a run after its start, the step already
under way is not reported (its beginning was missed).
"""

from compass_walker.components.analyzer import AnalyzerCore
from compass_walker.components.messages import AppliedTorque, Command, GaitMetrics
from compass_walker.components.simulator import validate_command
from compass_walker.topics import APPLIED_TORQUE, CONTROLLER_TORQUE, GAIT_METRICS, HEEL_STRIKE
from compass_walker.topics import VIRTUAL_GRAVITY
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from . import params, spin
from .convert import command_from_msg, heel_strike_from_msg, Outputs, qos, StateGate
from .convert import state_from_msg, topic_class

NOTE = 'the analysis uses the model and physical parameters only'
HELD_BACK_CHECK = 2.0  # s, wall clock: how often a step waiting for applied torques is checked


class AnalyzerNode(Node):
    """Recomputes virtual gravity and per-step gait metrics from the raw streams."""

    def __init__(self, **kwargs):
        super().__init__('analyzer', **kwargs)
        params.declare(self, params.CONFIG_NAMES + ('wait_for_publishers',),
                       notes={name: NOTE for name in ('law', 'phi', 'mu')})
        self.config = params.walker_config(self, params.CONFIG_NAMES)
        self.out = Outputs(self, (VIRTUAL_GRAVITY, GAIT_METRICS))
        self._new_analysis(None)
        needed = [(topic, self.create_subscription(topic_class(topic), topic, callback,
                                                   qos(topic)))
                  for topic, callback in ((CONTROLLER_TORQUE.name, self._on_torque),
                                          (APPLIED_TORQUE.name, self._on_applied),
                                          (HEEL_STRIKE.name, self._on_heel_strike))]
        self.gate = StateGate(self, self._on_state, needed,
                              self.get_parameter('wait_for_publishers').value)
        self._waiting = None
        self.create_timer(HELD_BACK_CHECK, self._check_held_back,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f'analysing the {self.config.model} walker')

    def _check_held_back(self):
        """Warn (once a step) when a step waits for the same applied torques two checks running."""
        waiting = self.core.missing_torques()
        if waiting is None:
            self._waiting = None
            return
        step, missing = waiting
        if self._waiting == (step, missing[0]):
            self.get_logger().warning(
                f'step {step} is held back: no {APPLIED_TORQUE.name} for {len(missing)} '
                f'tick(s) from t = {missing[0]:.6f} s; its metrics, and those after it, wait '
                'for them (messages lost?)')
            self._waiting = (step, 'warned')
        elif self._waiting != (step, 'warned'):
            self._waiting = (step, missing[0])

    def _new_analysis(self, first_state):
        self.core = AnalyzerCore(self.config)
        self.last_t = None
        self.partial_step = None
        if first_state is not None:
            self.get_logger().info(
                f'time went back to t = {first_state.t:g} s (simulator reset): new analysis')

    def _emit(self, outputs):
        for item in outputs:
            if isinstance(item, GaitMetrics):
                if item.step_index == self.partial_step:
                    continue
                self.get_logger().info(
                    f'step {item.step_index}: period {item.period:.6f} s, '
                    f'speed {item.speed:.6f} m/s, SR {item.specific_resistance:.6g}, '
                    f'step length {item.step_length:.6f} m, '
                    f'restored {item.restored_energy:.6g} J, '
                    f'heel-strike loss {item.heel_strike_loss:.6g} J')
            self.out.publish(item)

    def _on_state(self, msg):
        state = state_from_msg(msg)
        if self.last_t is not None and state.t < self.last_t - 1e-9:
            self._new_analysis(state)
        if self.last_t is None and state.t > 0.0:
            self.partial_step = state.step_index
            self.get_logger().warning(
                f'joined the run at t = {state.t:.6f} s: step {state.step_index} started '
                'before, its metrics are not reported')
        self.last_t = state.t if self.last_t is None else max(self.last_t, state.t)
        self._emit(self.core.on_state(state))

    def _validated(self, topic, msg, kind):
        torque = command_from_msg(msg, kind)
        try:
            validate_command(torque.u)
        except ValueError as exc:
            self.get_logger().warning(f'ignored {topic} stamped t = {torque.t:.9f} s: {exc}')
            return None
        return torque

    def _on_torque(self, msg):
        command = self._validated(CONTROLLER_TORQUE.name, msg, Command)
        if command is not None:
            self._emit(self.core.on_command(command))

    def _on_applied(self, msg):
        applied = self._validated(APPLIED_TORQUE.name, msg, AppliedTorque)
        if applied is not None:
            self._emit(self.core.on_applied(applied))

    def _on_heel_strike(self, msg):
        self._emit(self.core.on_heel_strike(heel_strike_from_msg(msg)))


def main(args=None):
    """Run the analyzer node until SIGINT."""
    return spin.run([('analyzer', AnalyzerNode)], args)
