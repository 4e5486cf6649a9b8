# Generalised virtual gravity at the CoM and its orthogonal projections on drg (Eqs. 5-7, 19-24, 32).
std_msgs/Header header          # stamp: simulation time of the sample
float64[2] f_g                  # generalised virtual gravity f_g = Jg^-T S u (N), Eq. 5; NaN when singular
float64[2] f1                   # ankle-torque part f_1 (N), Eq. 6; NaN when singular
float64[2] f2                   # hip-torque part f_2 (N), Eq. 6; NaN when singular
float64[2] p_f_g                # projection of f_g on drg (N), Eq. 19
float64[2] p_f1                 # projection of f_1 on drg (N), Eq. 20
float64[2] p_f2                 # projection of f_2 on drg (N), Eq. 20
float64 pf1                     # coefficient of p_f1 (N), Eq. 22
float64 pf2                     # coefficient of p_f2 (N), Eq. 22
float64 pfg                     # coefficient of p_f_g (N), Eq. 22
float64 p_f_g_perp_norm         # |f_g - p_f_g| (N), Eq. 24; NaN when singular
bool singular                   # true where det(Jg) is ~0 (theta1 = theta2): raw f_g not finite
