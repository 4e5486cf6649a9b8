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
Malformed commands on both command topics never reach the integrator.

A second publisher sends, during the run, a wrong-length and a NaN
Float64MultiArray on ``/controller/commands`` and a NaN, an infinite and a
wrongly stamped TorqueCommand on ``/controller/torque``: each is rejected
with a logged error naming the problem, and the run's metrics equal an
undisturbed run's.
"""

import math

from compass_walker.components.runner import run_lockstep
from compass_walker.ros.convert import qos, topic_class
from compass_walker.topics import CONTROLLER_COMMANDS, CONTROLLER_TORQUE, GAIT_FAILURE
from compass_walker.topics import GAIT_METRICS, WALKER_STATE
from walker_suite import as_dicts, Collector, config, max_relative_difference
from walker_suite import SAME_RUN_RTOL, start_suite, wait_for_metrics

DT = 0.004
STEPS = 3


def test_malformed_commands_are_rejected_and_do_not_change_the_run(start_node, ros_node):
    node = ros_node.node
    torque_pub = node.create_publisher(topic_class(CONTROLLER_TORQUE.name),
                                       CONTROLLER_TORQUE.name, qos(CONTROLLER_TORQUE.name))
    commands_pub = node.create_publisher(topic_class(CONTROLLER_COMMANDS.name),
                                         CONTROLLER_COMMANDS.name,
                                         qos(CONTROLLER_COMMANDS.name))
    collector = Collector(ros_node, GAIT_METRICS.name, GAIT_FAILURE.name, WALKER_STATE.name)
    procs = start_suite(start_node, {'control_period': DT, 'steps': STEPS}, own_subscribers=1,
                        collector=collector, ros_node=ros_node)
    states = collector[WALKER_STATE.name]
    ros_node.spin_until(  # the simulator and the analyzer hear this test's publishers
        lambda: (torque_pub.get_subscription_count() >= 2
                 and commands_pub.get_subscription_count() >= 1 and states),
        30, 'matched command publishers')

    def torque(stamp, values):
        msg = topic_class(CONTROLLER_TORQUE.name)()
        msg.header.stamp = stamp
        msg.torque = values
        return msg

    def commands(values):
        msg = topic_class(CONTROLLER_COMMANDS.name)()
        msg.data = values
        return msg

    stamp = states[-1].header.stamp
    commands_pub.publish(commands([1.0]))
    commands_pub.publish(commands([math.nan, 0.0]))
    commands_pub.publish(commands([0.0, 1.0, 2.0]))
    torque_pub.publish(torque(stamp, [math.nan, 0.0]))
    torque_pub.publish(torque(stamp, [0.0, math.inf]))
    future = type(stamp)(sec=stamp.sec + 50, nanosec=stamp.nanosec)  # never a tick of this run
    torque_pub.publish(torque(future, [5.0, 5.0]))

    ours = wait_for_metrics(ros_node, collector, STEPS, procs)
    assert not collector[GAIT_FAILURE.name]
    sim_log = procs['simulator'].log()
    for problem in (('rejected /controller/commands: command must have 2 elements '
                     '[ankle u1, hip u2] (got 1); not integrated'),
                    ('rejected /controller/commands: command torques must be finite '
                     '(got [nan, 0.0])'),
                    ('rejected /controller/torque: command torques must be finite '
                     '(got [nan, 0.0])'),
                    'but the simulation waits for the command of t ='):
        assert problem in sim_log, (problem, sim_log)
    assert 'ERROR' in sim_log
    assert 'ignored /controller/torque' in procs['analyzer'].log()

    reference, failure = run_lockstep(config(DT), STEPS)
    assert failure is None
    worst = max_relative_difference(ours, as_dicts(reference))
    assert worst[0] <= SAME_RUN_RTOL, worst
    for name, proc in procs.items():
        assert proc.stop() == 0, (name, proc.log())
