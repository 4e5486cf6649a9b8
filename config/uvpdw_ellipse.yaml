# Beyond the paper: UVPDW (phi = 0.01 rad) on elliptical feet, RX = 0.5 m across, RZ = 0.4 m along the leg.
#
# ROS 2 parameter file: the '/**' wildcard applies it to every node (simulator,
# controller, analyzer, walker), and the standalone runner reads the same
# 'ros__parameters' mapping.  Units SI (kg, m, s, rad, N m); parameter
# meanings in docs/ros.md.  Keep doubles written as doubles (0.0, not 0):
# rclpy rejects an integer for a parameter declared as double.
/**:
  ros__parameters:
    # model: flat | semicircular | virtual_flat ; law: passive | ctr | uvpdw | virtual_ankle
    model: semicircular
    law: uvpdw
    # physical parameters, Table I (R: foot radius, 0 = point/flat feet)
    mH: 10.0
    m: 5.0
    a: 0.5
    b: 0.5
    R: 0.0
    # foot profile (docs/feet.md): point | circle:R | ellipse:RX,RZ | fourier:C0,C1,... | file:PATH
    foot: "ellipse:0.5,0.4"
    g: 9.81
    # ground inclination gamma (rad, > 0 descends in +X); 0 = level ground
    slope: 0.0
    # virtual slope angle phi (rad) of virtual passive dynamic walking
    phi: 0.01
    # CTR torque ratio mu (used by law ctr only)
    mu: 0.0
    # control / simulation loop
    control_period: 0.001      # s, controller sample period (zero-order hold)
    lockstep: true             # simulator waits for each control input
    real_time_factor: 0.0      # 0.0 = as fast as possible, 1.0 = wall-clock real time
    steps: 0                   # heel strikes to simulate, 0 = unlimited (until stopped)
    max_ankle_torque: 0.0      # N m, |u1| saturation, 0.0 = no limit
    max_hip_torque: 0.0        # N m, |u2| saturation, 0.0 = no limit
