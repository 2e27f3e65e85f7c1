# The start and the goal states: the flat block on the palm surface, y = w_m + w_o = 0.01 + 0.0225.
# The palm starts turning clockwise at 8 rad/s.  Why:
# a flat slide with mu w_o / l_o = 1.32 > 1 needs the palm's angular acceleration to balance the
# friction's moment (docs/model.md, two-point sliding), so over the 0.2 s slide the palm's rate
# rises by ~8-15 rad/s whatever the plan.  From rest it ends at ~13 rad/s, where the normal force's
# Coriolis part (2 m thd_m xd_o) moves ~8 % of the weight per 10 mm/s of sliding-speed error, more
# than the 1 mm camera can resolve (its speed is uncertain by ~20 mm/s there): closed loop with
# the camera held 0 / 100 such slides.  Starting at -8 rad/s lets the rate pass through zero
# instead: the plans end at a median +10 rad/s (4.5-15), and the slide controller, which sets the
# palm's turn from the contact forces (docs/control.md), keeps |rate| under ~8 rad/s, where the
# Coriolis part is small: closed loop with the camera, the slide holds 100 / 100.
name: slide-5cm
description: Slide (LL) the flat block 5 cm to the left along the palm, sliding at
  0.2 m/s; the palm (tilted -0.3 rad, turning at -8 rad/s) must spin up (docs/model.md,
  two-point sliding)
mode: slide
combination: LL
params: {}
start:
  x: 0.0
  y: 0.0325
  theta: 0.0
  vx: -0.2
  vy: 0.0
  omega: 0.0
goal:
  x: -0.05
  y: 0.0325
  theta: 0.0
  vx: -0.2
  vy: 0.0
  omega: 0.0
palm_start:
  x: 0.0
  y: 0.0
  theta: -0.3
  vx: 0.0
  vy: 0.0
  omega: -8.0
x_on_palm: 0.0
max_samples: 40000
dt: 0.01
weights:
- 1.0
- 1.0
- 0.5
- 0.16666666666666666
- 0.16666666666666666
- 0.16666666666666666
goal_bias: 0.3
num_inputs: 10
coef: 0.1
tolerance:
- 0.005
- 0.005
- 0.1745
- 0.15
- 0.1
- 0.1745
workspace:
  x:
  - -0.09
  - 0.09
  y:
  - 0.0
  - 0.1
  theta:
  - -0.5
  - 0.5
  v_max: 0.5
  omega_max: 3.0
accel_bounds:
- 10.0
- 10.0
- 50.0
accel_center:
- 0.0
- 0.0
- 0.0
n_check: 4
