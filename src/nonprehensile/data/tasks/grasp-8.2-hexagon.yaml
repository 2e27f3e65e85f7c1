# Written by tools/write_shape_tasks.py from the shape's geometry (planning/tasks/shapes.py);
# the states with a corner on the palm carry every digit. Edit the tool, not this file.
name: grasp-8.2-hexagon
description: 'Thesis 8.2''s carry with the built-in hexagon: grasp from rest at the origin to (-0.3 m, 0.1 m, 0)
  at rest'
mode: grasp
combination: FF
params:
  polygon: {name: hexagon}
start: {x: 0.0, y: 0.0, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0}
goal: {x: -0.3, y: 0.1, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0}
palm_start: {x: 0.0, y: 0.0, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0}
x_on_palm: 0.0
max_samples: 100000
dt: 0.01
weights: [1.0, 1.0, 0.5, 0.16666666666666666, 0.16666666666666666, 0.16666666666666666]
goal_bias: 0.3
num_inputs: 10
coef: 0.3
tolerance: [0.05, 0.05, 0.17453292519943295, 0.1, 0.1, 0.17453292519943295]
workspace:
  x: [-0.35, 0.15]
  y: [-0.15, 0.35]
  theta: [-3.141592653589793, 3.141592653589793]
  v_max: 0.3
  omega_max: 3.141592653589793
accel_bounds: [10.0, 10.0, 100.0]
accel_center: [0.0, 0.0, 0.0]
n_check: 4
