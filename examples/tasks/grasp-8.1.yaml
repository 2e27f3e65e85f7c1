name: grasp-8.1
description: 'Thesis 8.1 / Appendix C: grasp from rest at the origin to (-0.2 m, 0.1
  m, -pi/12) at rest'
mode: grasp
combination: FF
params: {}
start:
  x: 0.0
  y: 0.0
  theta: 0.0
  vx: 0.0
  vy: 0.0
  omega: 0.0
goal:
  x: -0.2
  y: 0.1
  theta: -0.2617993877991494
  vx: 0.0
  vy: 0.0
  omega: 0.0
palm_start:
  x: 0.0
  y: 0.0
  theta: 0.0
  vx: 0.0
  vy: 0.0
  omega: 0.0
x_on_palm: 0.0
max_samples: 10000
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
coef: 0.3
tolerance:
- 0.05
- 0.05
- 0.17453292519943295
- 0.1
- 0.1
- 0.17453292519943295
workspace:
  x:
  - -0.25
  - 0.25
  y:
  - -0.25
  - 0.25
  theta:
  - -3.141592653589793
  - 3.141592653589793
  v_max: 0.3
  omega_max: 3.141592653589793
accel_bounds:
- 10.0
- 10.0
- 100.0
accel_center:
- 0.0
- 0.0
- 0.0
n_check: 4
# The thesis's planner, as in Appendix C: no contact margins and no palm limits (its 10 000
# samples solve 6 seeds in 10 so; with the default margins and limits, 3).  Its plans are not
# meant for a robot: grasp-8.2 is planned with the defaults.
margins:
  friction: 0.0
  normal_floor: 0.0
palm_limits:
  speed: .inf
  angular_speed: .inf
  accel: .inf
  angular_accel: .inf
