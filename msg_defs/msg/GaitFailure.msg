# The walker stopped walking: a typed result, not a crash.
std_msgs/Header header          # stamp: simulation time of the failure
uint32 step_index               # step during which it happened
string kind                     # one of: hip_on_ground, fell_backward, no_heel_strike, singularity, nonfinite_state, effort_limit
string reason                   # human-readable explanation
float64[4] state                # [theta1, theta2, dtheta1, dtheta2] at the failure (rad, rad/s)
