name: slide-5cm
description: Slide (LL) 5 cm to the left along a tilted, rotating palm
mode: slide
combination: null
params: {}
start:
  x: 0.0
  y: 0.0325
  theta: 0.0
  vx: -0.05
  vy: 0.0
  omega: 0.0
goal:
  x: -0.05
  y: 0.0325
  theta: 0.0
  vx: -0.05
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
- 0.005
- 0.1745
- 0.1
- 0.1
- 0.1745
workspace:
  x:
  - -0.1
  - 0.1
  y:
  - 0.0
  - 0.1
  theta:
  - -0.5
  - 0.5
  v_max: 0.5
  omega_max: 3.0
accel_bounds:
- 6.0
- 6.0
- 100.0
accel_center:
- 11.46
- -3.55
- 150.0
n_check: 4
