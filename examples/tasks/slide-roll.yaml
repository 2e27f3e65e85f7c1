name: slide-roll
description: 'Slide-roll (LN): on corner A, sliding left while tilting'
mode: slide-roll
combination: null
params: {}
start:
  x: -0.00778320349968821
  y: 0.039038901563360484
  theta: 0.3
  vx: -0.05
  vy: 0.0
  omega: 0.0
goal:
  x: -0.04
  y: 0.039038901563360484
  theta: 0.3
  vx: -0.05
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
max_samples: 3000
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
- 0.01
- 0.01
- 0.1745
- 0.2
- 0.2
- 0.5
workspace:
  x:
  - -0.1
  - 0.1
  y:
  - -0.05
  - 0.15
  theta:
  - -0.2
  - 1.6
  v_max: 1.0
  omega_max: 6.0
accel_bounds:
- 15.0
- 15.0
- 60.0
accel_center:
- 0.0
- 0.0
- 0.0
n_check: 4
