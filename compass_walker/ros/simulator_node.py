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
The ``simulator`` node: SimulatorCore ticked over topics.

Lockstep (default): publish the state of tick k (``/clock``, ``/walker/state``,
``/joint_states``), wait for the TorqueCommand stamped with tick k's time,
integrate one control period, publish the heel strikes of that period and the
state of tick k+1; repeat.  Without the awaited command for
``lockstep_timeout`` s of wall-clock time it warns and re-publishes the
state, so a (re)started controller picks the run up where it stopped.
Free-running (``lockstep: false``): one tick per ``control_period /
real_time_factor`` with the latest valid command (``LatestCommand``: the
stamped TorqueCommand; ``/controller/commands`` only while /controller/torque
has no publisher and none has come).  A tick whose own command has not
arrived holds the previous one: it is counted, warned about (throttled) and
summed up when the run ends.  The first tick of a run waits for a command (at
most ``lockstep_timeout``).  Each tick's held torque is published on
``/walker/applied_torque``.

A command that is not two finite numbers, or (lockstep) not stamped with the
awaited tick, is rejected with a logged error and never integrated.  A fall
is published on ``/walker/gait_failure``; the node then holds until
``~/reset``.  See docs/ros.md.
"""

import math
import time

from compass_walker.components.messages import Command
from compass_walker.components.simulator import initial_state, LatestCommand, SimulatorCore, ticks
from compass_walker.components.simulator import validate_command
from compass_walker.topics import CLOCK, config_fields, CONTROLLER_COMMANDS, CONTROLLER_TORQUE
from compass_walker.topics import APPLIED_TORQUE, GAIT_FAILURE, HEEL_STRIKE, JOINT_STATES, stamp_ns
from compass_walker.topics import WALKER_CONFIG, WALKER_STATE
from compass_walker_msgs.srv import Reset
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_srvs.srv import Trigger

from . import params, spin
from .convert import Outputs, qos, stamp_to_ns, topic_class

RUNTIME = ('real_time_factor', 'lockstep_timeout')
NOTES = dict.fromkeys(
    ('law', 'phi', 'mu', 'max_ankle_torque', 'max_hip_torque'),
    "recorded in /walker/config; the controller node's parameter is the one in effect")
CONFIG_NAMES = params.CONFIG_NAMES + ('lockstep', 'real_time_factor', 'steps', 'initial_state')
WATCHDOG_PERIOD = 0.05   # s, wall clock: start condition and lockstep timeout
PACE_PERIOD = 0.001      # s, wall clock: pacing / free-running timer
FREE_BATCH = 0.005       # s, wall clock: free-running ticks per timer callback at most
THROTTLE_PERIOD = 1.0  # s: the same kind of warning or rejection is logged at most this often


def _fmt(values):
    return '[' + ', '.join(f'{v:.6g}' for v in values) + ']'


class SimulatorNode(Node):
    """Publishes the walker's state each tick; integrates on each accepted command."""

    def __init__(self, defaults=None, **kwargs):
        super().__init__('simulator', **kwargs)
        params.declare(self, params.SIMULATOR_NAMES, runtime=RUNTIME, notes=NOTES,
                       defaults=defaults)
        self.config = params.walker_config(self, CONFIG_NAMES)
        self.lockstep = self.config.lockstep
        self.rtf = self.config.real_time_factor
        self.timeout = self.get_parameter('lockstep_timeout').value
        self.wait_for = self.get_parameter('wait_for_subscribers').value
        self.x0 = initial_state(self.config)
        self.core = SimulatorCore(self.config, self.x0)

        self.started = False
        self.paused = False
        self.stopped = None       # why the run holds: 'fall', 'controller failure', 'finished'
        self.awaiting_ns = None   # lockstep: stamp of the published state awaiting its torque
        self.pending_u = None     # lockstep: accepted torque, waiting for pacing or resume
        self.hold = LatestCommand(self.config.control_period)  # free-running
        self.last_publish = time.monotonic()
        self.anchor = time.monotonic()
        self._throttle = {}

        self.out = Outputs(self, (WALKER_CONFIG, CLOCK, WALKER_STATE, JOINT_STATES,
                                  APPLIED_TORQUE, HEEL_STRIKE, GAIT_FAILURE))
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.torque_sub = self._subscribe(CONTROLLER_TORQUE.name, self._on_torque)
        self._subscribe(CONTROLLER_COMMANDS.name, self._on_commands)
        self._subscribe(GAIT_FAILURE.name, self._on_failure)
        self.create_service(Reset, '~/reset', self._on_reset)
        self.create_service(Trigger, '~/pause', self._on_pause)
        self.create_service(Trigger, '~/resume', self._on_resume)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(WATCHDOG_PERIOD, self._on_watchdog, clock=steady)
        self.pacer = self.create_timer(PACE_PERIOD, self._on_pace, clock=steady)
        self._update_pacer()

        self.out.publish_fields(WALKER_CONFIG.name, config_fields(self.config))
        mode = (f'lockstep (timeout {self.timeout:g} s)' if self.lockstep
                else 'free-running')
        pace = f'{self.rtf:g}' if self.rtf > 0 else '0 (as fast as possible)'
        self.get_logger().info(
            f'{self.config.model} walker, control period {self.config.control_period:g} s, '
            f'{mode}, real-time factor {pace}, steps {self.config.steps or "unlimited"}, '
            f'x0 = {_fmt(self.x0)}; waiting for {self.wait_for} subscriber(s) of '
            f'{WALKER_STATE.name}' + (f' and a publisher of {CONTROLLER_TORQUE.name}'
                                      if self.lockstep else ''))

    def _subscribe(self, topic, callback):
        return self.create_subscription(topic_class(topic), topic, callback, qos(topic))

    # ---- publishing and integrating -----------------------------------------------------------
    def _publish_state(self):
        """Publish /clock, /walker/state and /joint_states of the current tick."""
        state = self.core.state()
        self.out.publish(state)
        self.out.publish(self.core.joint_states())
        self.last_publish = time.monotonic()
        self.awaiting_ns = (stamp_ns(state.t) if self.lockstep and self.stopped is None
                            else None)
        return state

    def _advance(self, u):
        """Integrate one control period holding ``u``; publish what it produced."""
        result = self.core.tick(Command(self.core.t, u))
        if result.applied is not None:
            self.out.publish(result.applied)
        for strike in result.heel_strikes:
            self.out.publish(strike)
        state = result.state
        steps = self.config.steps
        if result.failure is not None:
            self.stopped = 'fall'
            self._publish_state()
            self.out.publish(result.failure)
            self.get_logger().error(
                f'the walker fell at t = {result.failure.t:.6f} s in step '
                f'{result.failure.step_index}: {result.failure.kind}: {result.failure.reason}'
                f'{self._hold_summary()}; holding until ~/reset')
        elif steps and state.step_index >= steps:
            self.stopped = 'finished'
            self._publish_state()
            self.get_logger().info(
                f'completed {steps} steps at t = {state.t:.6f} s{self._hold_summary()}; '
                'holding until ~/reset')
        else:
            self._publish_state()

    def _due(self, t):
        return self.anchor + t / self.rtf

    def _reanchor(self):
        self.anchor = time.monotonic() - (self.core.t / self.rtf if self.rtf > 0 else 0.0)

    def _running(self):
        return self.started and not self.paused and self.stopped is None

    def _maybe_step(self):
        """Lockstep: integrate the accepted command unless paused or ahead of the pace."""
        if self.pending_u is None or not self._running():
            return
        if self.rtf > 0 and time.monotonic() < self._due(self.core.t + self.core.dt):
            return  # the pacer calls again
        u, self.pending_u = self.pending_u, None
        self._advance(u)

    def _on_pace(self):
        if self.lockstep:
            self._maybe_step()
            return
        if self._awaiting_first_command():
            return
        deadline = time.monotonic() + FREE_BATCH
        while self._running():
            now = time.monotonic()
            if now > deadline or (self.rtf > 0 and now < self._due(self.core.t + self.core.dt)):
                break
            self._advance(self._take_latest())

    def _awaiting_first_command(self):
        """Free-running: a run's first tick waits up to ``lockstep_timeout`` for a command, so
        it does not begin with zero torque; the pace starts when the command comes."""
        hold = self.hold
        if not self._running() or hold.ticks or hold.t_ns is not None or hold.unstamped:
            return False
        if time.monotonic() - self.last_publish <= self.timeout:
            self._reanchor()
            return True
        self.get_logger().warning(
            f'free-running: no command within {self.timeout:g} s of the first state; '
            'starting with zero torque')
        return False

    def _take_latest(self):
        """Free-running: the command to hold over this tick; warn when it is not this tick's."""
        tick_ns = stamp_ns(self.core.t)
        u, age = self.hold.take(tick_ns)
        if age:
            self._throttled('late', self.get_logger().warning,
                            f'free-running: no {CONTROLLER_TORQUE.name} for t = '
                            f'{tick_ns / 1e9:.6f} s at its tick; held the one of t = '
                            f'{self.hold.t_ns / 1e9:.6f} s ({ticks(age)} old)')
        elif age is None and not self.hold.unstamped:
            self._throttled('late', self.get_logger().warning,
                            f'free-running: no command yet at t = {tick_ns / 1e9:.6f} s; '
                            'holding zero torque')
        return u

    def _hold_summary(self):
        return '' if self.lockstep else f' ({self.hold.summary()})'

    def _update_pacer(self):
        if self.rtf > 0 or not self.lockstep:
            self._reanchor()
            self.pacer.reset()
        else:
            self.pacer.cancel()

    def _on_watchdog(self):
        if not self.started:
            if self._ready():
                self._start()
            return
        if (self.lockstep and self.awaiting_ns is not None and not self.paused
                and time.monotonic() - self.last_publish > self.timeout):
            self.get_logger().warning(
                f'no {CONTROLLER_TORQUE.name} for t = {self.awaiting_ns / 1e9:.6f} s '
                f'(step {self.core.stepper.step_index}) within {self.timeout:g} s; '
                're-publishing the state (is the controller running?)')
            self._publish_state()

    def _ready(self):
        state_pub = self.out.publishers[WALKER_STATE.name]
        if state_pub.get_subscription_count() < self.wait_for:
            return False
        return not self.lockstep or self._torque_publishers() > 0

    def _torque_publishers(self):
        count = getattr(self.torque_sub, 'get_publisher_count', None)
        return count() if count else self.count_publishers(CONTROLLER_TORQUE.name)

    def _start(self):
        self.started = True
        self._reanchor()
        self.get_logger().info(f'starting at t = {self.core.t:g} s')
        self._publish_state()

    # ---- commands ------------------------------------------------------------------------------
    def _throttled(self, key, log, text):
        """Log ``text`` unless the same ``key`` was logged less than THROTTLE_PERIOD ago."""
        now = time.monotonic()
        last, suppressed = self._throttle.get(key, (None, 0))
        if last is not None and now - last < THROTTLE_PERIOD:
            self._throttle[key] = (last, suppressed + 1)
            return
        self._throttle[key] = (now, 0)
        log(text + (f' ({suppressed} more since the last report)' if suppressed else ''))

    def _reject(self, topic, kind, problem, warn=False):
        """Log a rejected command (each kind at most once per THROTTLE_PERIOD)."""
        log = self.get_logger().warning if warn else self.get_logger().error
        self._throttled((topic, kind), log, f'rejected {topic}: {problem}; not integrated')

    def _validated(self, topic, values):
        try:
            return validate_command(list(values))
        except ValueError as exc:
            kind = 'length' if 'elements' in str(exc) else 'value'
            self._reject(topic, kind, str(exc))
            return None

    def _on_torque(self, msg):
        t_ns = stamp_to_ns(msg.header.stamp)
        u = self._validated(CONTROLLER_TORQUE.name, msg.torque)
        if u is None:
            return
        if not self.lockstep:
            try:  # an older answer arriving late does not replace a newer one
                self.hold.offer(t_ns, u, stamp_ns(self.core.t))
            except ValueError as exc:
                self._reject(CONTROLLER_TORQUE.name, 'stamp', str(exc))
            return
        if self.awaiting_ns is None:
            return  # paused with a command in hand, stopped, or not started: nothing awaited
        if t_ns != self.awaiting_ns:
            late = t_ns < self.awaiting_ns
            self._reject(CONTROLLER_TORQUE.name, 'stale' if late else 'stamp',
                         f'stamped t = {t_ns / 1e9:.9f} s, but the simulation waits for the '
                         f'command of t = {self.awaiting_ns / 1e9:.9f} s'
                         + (' (a late duplicate)' if late else ''), warn=late)
            return
        self.awaiting_ns = None
        self.pending_u = u
        self._maybe_step()

    def _on_commands(self, msg):
        u = self._validated(CONTROLLER_COMMANDS.name, msg.data)
        if u is not None and not self.lockstep and not self._torque_publishers():
            self.hold.offer_unstamped(u)  # unstamped: only from a controller without TorqueCommand

    def _on_failure(self, msg):
        if self.stopped is not None or not self.started:
            return  # our own report, or one for a run that is over
        t_ns = stamp_to_ns(msg.header.stamp)
        if self.lockstep and t_ns != self.awaiting_ns:
            return
        if not self.lockstep and t_ns > stamp_ns(self.core.t):
            return
        self.stopped = 'controller failure'
        self.awaiting_ns = self.pending_u = None
        self.get_logger().error(
            f'the controller reported a gait failure at t = {t_ns / 1e9:.6f} s: {msg.kind}: '
            f'{msg.reason}; holding until ~/reset')

    # ---- services and parameters ---------------------------------------------------------------
    def _on_reset(self, request, response):
        x0 = [float(v) for v in request.state] or list(self.x0)
        if len(x0) != 4 or not all(math.isfinite(v) for v in x0):
            response.success = False
            response.message = ('state must be empty (the initial state) or 4 finite numbers '
                                f'[theta1, theta2, dtheta1, dtheta2] (got {list(request.state)})')
            self.get_logger().error(f'reset refused: {response.message}')
            return response
        try:
            core = SimulatorCore(self.config, x0)
        except (ValueError, ArithmeticError) as exc:
            response.success, response.message = False, f'cannot start from {x0}: {exc}'
            self.get_logger().error(f'reset refused: {response.message}')
            return response
        self.core = core
        self.stopped = self.awaiting_ns = self.pending_u = None
        self.hold = LatestCommand(self.config.control_period)
        response.success = True
        response.message = f'reset to t = 0, x0 = {_fmt(x0)}'
        self.get_logger().info(response.message)
        if self.started:
            self._reanchor()
            self._publish_state()
        return response

    def _on_pause(self, request, response):
        response.success = True
        response.message = ('already paused' if self.paused
                            else f'paused at t = {self.core.t:.6f} s')
        self.paused = True
        self.get_logger().info(response.message)
        return response

    def _on_resume(self, request, response):
        response.success = True
        response.message = (f'resumed at t = {self.core.t:.6f} s' if self.paused
                            else 'not paused')
        if self.paused:
            self.paused = False
            self.last_publish = time.monotonic()
            self._reanchor()
            self._maybe_step()
        self.get_logger().info(response.message)
        return response

    def _on_set_parameters(self, parameters):
        for parameter in parameters:
            if parameter.name == 'real_time_factor':
                self.rtf = float(parameter.value)
                self._update_pacer()
                self._maybe_step()  # a command held back by the old pace
            elif parameter.name == 'lockstep_timeout':
                self.timeout = float(parameter.value)
        return SetParametersResult(successful=True)


def main(args=None):
    """Run the simulator node until SIGINT."""
    return spin.run([('simulator', SimulatorNode)], args)
