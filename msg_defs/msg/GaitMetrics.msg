# Descriptors of one completed step (post-impact to the next heel strike), Eqs. 28-31 and 39.
std_msgs/Header header          # stamp: simulation time of the heel strike ending the step
uint32 step_index               # index of the step
float64 period                  # step period T (s)
float64 step_length             # distance between the old and the new contact point (m)
float64 com_advance             # CoM advance dXg over the step (m)
float64 speed                   # walking speed v = dXg / T (m/s), Eq. 30
float64 specific_resistance     # p / (M g v) with the real actuators' absolute powers, Eqs. 28-29
float64 restored_energy         # dE = E(T-) - E(0+) (J), Eq. 31
float64 heel_strike_loss        # -dE_hs >= 0 at the heel strike ending the step (J), Eq. 39
