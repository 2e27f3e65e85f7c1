# Written by tools/write_shape_tasks.py from the shape's geometry (planning/tasks/shapes.py);
# the states with a corner on the palm carry every digit. Edit the tool, not this file.
name: roll-balance-bar
description: The built-in bar rolled (FN, pivot on face 0's corner A) from a 0.899 rad tilt at rest up to the balance
  angle 1.4464 rad at rest (COM above the pivot)
mode: roll
combination: FN
params:
  polygon: {name: bar}
start: {x: -0.023772256463382244, y: 0.053025201556499486, theta: 0.899, vx: 0.0, vy: 0.0, omega: 0.0}
goal: {x: -0.049999999999999996, y: 0.06038911092686594, theta: 1.446441332248135, vx: 0.0, vy: 0.0, omega: 0.0}
palm_start: {x: 0.0, y: 0.0, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0}
x_on_palm: 0.0
max_samples: 20000
dt: 0.01
weights: [1.0, 1.0, 0.5, 0.16666666666666666, 0.16666666666666666, 0.16666666666666666]
goal_bias: 0.3
num_inputs: 10
coef: 0.3
tolerance: [0.01, 0.01, 0.05, 0.1, 0.1, 0.3]
workspace:
  x: [-0.076, 0.021]
  y: [0.0, 0.081]
  theta: [-0.001, 1.561]
  v_max: 0.5
  omega_max: 8.0
accel_bounds: [10.0, 10.0, 50.0]
accel_center: [0.0, 0.0, 0.0]
n_check: 4
