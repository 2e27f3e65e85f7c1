# the flat block's corners lie on the palm surface at y = w_m + w_o = 0.0325: the start is 5 cm
# above that (0.0825), the goal 5 mm (0.0375).
name: flight-catch
description: 'Free flight (NN): tossed 5 cm above the palm at 0.2 m/s (relative),
  the block flies ballistically; the palm moves to meet it flat, 5 mm below its corners,
  with a small relative velocity (landing-ready)'
mode: free-flight
combination: NN
params: {}
start:
  x: 0.0
  y: 0.0825
  theta: 0.0
  vx: 0.0
  vy: 0.2
  omega: 0.0
goal:
  x: 0.0
  y: 0.0375
  theta: 0.0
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
max_samples: 15000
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
- 0.02
- 0.004
- 0.1
- 0.1
- 0.1
- 0.5
workspace:
  x:
  - -0.1
  - 0.1
  y:
  - 0.0325
  - 0.2
  theta:
  - -0.5
  - 0.5
  v_max: 1.0
  omega_max: 3.0
accel_bounds:
- 10.0
- 10.0
- 20.0
accel_center:
- 0.0
- -3.833
- 0.0
n_check: 4
