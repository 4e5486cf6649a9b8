# Joint torques computed by the controller for one simulator tick (lockstep handshake).
# The same torques also go out as std_msgs/Float64MultiArray on /controller/commands
# (ros2_control effort-controller shape, joint order [stance_ankle, hip]).
std_msgs/Header header          # stamp: simulation time of the WalkerState these torques answer
float64[2] torque               # [ankle u1, hip u2] (N m); u1 acts on theta1, u2 on thetaH = theta1 - theta2 (S of Eq. 1)
