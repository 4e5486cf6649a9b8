"""The suite's topic table: names and message types shared by the bag I/O and the ROS nodes.

Pure Python on purpose (no rosbags, no rclpy, no numpy): the ROS 2 nodes import this module to
publish on exactly the topics that ``compass_walker.bags`` writes and reads.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Topic:
    """One topic of the suite: ROS name, message type and the ``BagData`` attribute it loads into."""

    name: str
    msgtype: str
    key: str
    doc: str


JOINT_STATES = Topic(
    "/joint_states", "sensor_msgs/msg/JointState", "joint_states", "joint angles and rates")
WALKER_STATE = Topic(
    "/walker/state", "compass_walker_msgs/msg/WalkerState", "state", "model state x, CoM, energy")
CONTROLLER_COMMANDS = Topic(
    "/controller/commands", "std_msgs/msg/Float64MultiArray", "commands",
    "torques [ankle u1, hip u2] (N m)")
HEEL_STRIKE = Topic(
    "/walker/heel_strike", "compass_walker_msgs/msg/HeelStrike", "heel_strikes",
    "impact events")
VIRTUAL_GRAVITY = Topic(
    "/analyzer/virtual_gravity", "compass_walker_msgs/msg/VirtualGravity", "virtual_gravity",
    "generalised virtual gravity and projections")
GAIT_METRICS = Topic(
    "/analyzer/gait_metrics", "compass_walker_msgs/msg/GaitMetrics", "gait_metrics",
    "per-step descriptors")
GAIT_FAILURE = Topic(
    "/walker/gait_failure", "compass_walker_msgs/msg/GaitFailure", "failures",
    "the walker stopped walking")
CLOCK = Topic("/clock", "rosgraph_msgs/msg/Clock", "clock", "simulation time")

TOPICS: tuple[Topic, ...] = (
    JOINT_STATES,
    WALKER_STATE,
    CONTROLLER_COMMANDS,
    HEEL_STRIKE,
    VIRTUAL_GRAVITY,
    GAIT_METRICS,
    GAIT_FAILURE,
    CLOCK,
)
"""Every topic of the suite, in the order the bag writer registers them."""

TOPIC_TYPES: dict[str, str] = {topic.name: topic.msgtype for topic in TOPICS}
"""Topic name -> message type, e.g. ``'/walker/state' -> 'compass_walker_msgs/msg/WalkerState'``."""
