# The start and the goal states: the flat block on the palm surface, y = w_m + w_o = 0.01 + 0.0225.
name: slide-5cm
description: Slide (LL) the flat block 5 cm to the left along the palm, sliding at
  0.2 m/s; the palm (tilted -0.3 rad) must spin up (docs/model.md, two-point sliding)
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
  omega: 0.0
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
