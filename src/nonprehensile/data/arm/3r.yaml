# The planar 3R arm whose third link is the palm (docs/arm.md). SI units, angles in radians.
# The thesis fixes the two 20 cm links; the rest is our choice.
l1: 0.20                 # joint 1 -> joint 2 [m] (thesis)
l2: 0.20                 # joint 2 -> joint 3 [m] (thesis)
wrist_in_palm: [-0.10, 0.0]   # joint 3 in the palm frame M: the palm's left end [m]
base_xy: [-0.25, -0.17]  # joint 1 in W [m]: every built-in plan's palm path within reach
base_angle: 1.5707963267948966   # link 1 at q1 = 0 points up the incline (+y in W)
q_min: [-2.9670597283903604, -2.9670597283903604, -2.9670597283903604]   # -170 deg each
q_max: [2.9670597283903604, 2.9670597283903604, 2.9670597283903604]      # +170 deg each
qd_max: [10.0, 15.0, 25.0]       # joint speeds [rad/s]
qdd_max: [300.0, 400.0, 600.0]   # joint accelerations [rad/s^2]
min_abs_det: 0.002       # |det J| = l1 l2 |sin q2| below this is a singularity [m^2] (|q2| < 2.9 deg)
elbow: -1                # preferred branch: the sign of q2
