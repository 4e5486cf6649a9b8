# State of the compass walker in the model's own coordinates.
# Angles are measured from the world vertical (ground normal on level ground) to the
# foot->hip vector of each leg, positive in the walking direction (+X).
std_msgs/Header header          # stamp: simulation time
uint32 step_index               # number of heel strikes since the last reset
uint8 stance_leg                # physical id (0 or 1) of the leg in contact
float64[4] state                # [theta1 stance (rad), theta2 swing (rad), dtheta1 (rad/s), dtheta2 (rad/s)]
float64[2] com                  # CoM position [Xg, Zg] (m), world frame, X along the ground
float64[2] com_velocity         # CoM velocity [dXg, dZg] (m/s), Eqs. 4 and 38
float64 contact_x               # X of the stance foot's contact point (m), world frame
float64 energy                  # mechanical energy E (J), Eq. 2
