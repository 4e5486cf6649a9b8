"""Physical joint view of the model state (sensor_msgs/JointState on /joint_states).

Joints, by physical leg id (docs/conventions.md): ``leg0_ankle`` and ``leg1_ankle`` report each
leg's absolute angle from the ground normal (the ankle angle of a flat foot lying on the ground)
and ``hip`` the angle of leg 1 relative to leg 0, theta_leg1 - theta_leg0. Efforts are the torques
acting on those coordinates: the ankle torque u1 on the stance leg's ankle (0 on the swing leg's)
and the hip torque u2, which acts on thetaH = theta_stance - theta_swing.
"""
from __future__ import annotations

from collections.abc import Sequence

JOINT_NAMES = ("leg0_ankle", "leg1_ankle", "hip")
COMMAND_JOINTS = ("stance_ankle", "hip")
"""Order of the torques in /controller/commands and TorqueCommand: [u1, u2] in model coordinates."""


def joint_state(state: Sequence[float], stance_leg: int, u: Sequence[float]
                ) -> tuple[list[float], list[float], list[float]]:
    """(position, velocity, effort) for JOINT_NAMES from the model state and the held torques."""
    t1, t2, d1, d2 = (float(v) for v in state[:4])
    u1, u2 = float(u[0]), float(u[1])
    if stance_leg == 0:
        pos, vel, eff = [t1, t2, t2 - t1], [d1, d2, d2 - d1], [u1, 0.0, -u2]
    else:
        pos, vel, eff = [t2, t1, t1 - t2], [d2, d1, d1 - d2], [0.0, u1, u2]
    return pos, vel, eff
