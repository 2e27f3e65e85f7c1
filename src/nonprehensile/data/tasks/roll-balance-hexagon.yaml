# Written by tools/write_shape_tasks.py from the shape's geometry (planning/tasks/shapes.py);
# the states with a corner on the palm carry every digit. Edit the tool, not this file.
name: roll-balance-hexagon
description: The built-in hexagon rolled (FN, pivot on face 0's corner A) from a 0.3 rad tilt at rest up to the
  balance angle 0.5236 rad at rest (COM above the pivot)
mode: roll
combination: FN
params:
  polygon: {name: hexagon}
start: {x: -0.008270196159808216, y: 0.03898125104855589, theta: 0.3, vx: 0.0, vy: 0.0, omega: 0.0}
goal: {x: -0.014860567888375994, y: 0.039721135776751994, theta: 0.5235987755982988, vx: 0.0, vy: 0.0, omega: 0.0}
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
  x: [-0.05, 0.021]
  y: [0.0, 0.06]
  theta: [-0.001, 1.037]
  v_max: 0.5
  omega_max: 8.0
accel_bounds: [10.0, 10.0, 50.0]
accel_center: [0.0, 0.0, 0.0]
n_check: 4
