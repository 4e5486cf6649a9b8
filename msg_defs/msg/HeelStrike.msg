# Heel-strike (contact) event: inelastic impact of the swing foot and leg exchange.
std_msgs/Header header          # stamp: simulation time of the impact
uint32 step_index               # index of the step that this impact ends (0 = first step)
uint8 previous_stance_leg       # physical id of the leg that leaves the ground
uint8 new_stance_leg            # physical id of the leg that becomes the stance leg
float64[4] pre_impact_state     # [theta1, theta2, dtheta1, dtheta2] just before impact (rad, rad/s)
float64[4] post_impact_state    # same, just after impact and leg exchange (rad, rad/s)
float64 contact_x               # X of the new contact point (m), world frame
float64 energy_lost             # heel-strike dissipation -dE_hs >= 0 (J), Eq. 39
