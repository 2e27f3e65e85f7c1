# Written by tools/write_shape_tasks.py from the shape's geometry (planning/tasks/shapes.py);
# the states with a corner on the palm carry every digit. Edit the tool, not this file.
kind: multi-mode
name: roll-back-triangle
description: The built-in triangle from a 0.287 rad tilt on face 0's corner A at rest, rolled back down through
  the impact of B into grasp, at rest
params:
  polygon: {name: triangle}
start:
  combination: FN
  state: {x: -0.0074380213942265155, y: 0.04046061030499609, theta: 0.287, vx: 0.0, vy: 0.0, omega: 0.0}
  palm: {x: 0.0, y: 0.0, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0}
goal:
  modes: [FF]
  state: {x: 0.0, y: 0.031016016652307445, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0}
  tolerance: [0.05, 0.05, 0.17453292519943295, 0.1, 0.1, 0.17453292519943295]
modes:
  roll:
    workspace:
      x: [-0.038, 0.024]
      y: [0.0, 0.068]
      theta: [-0.201, 0.587]
      v_max: 0.5
      omega_max: 8.0
    max_samples: 20000
    accel_bounds: [10.0, 10.0, 50.0]
  grasp:
    workspace:
      x: [-0.3, 0.3]
      y: [-0.3, 0.3]
      theta: [-3.141592653589793, 3.141592653589793]
      v_max: 0.5
      omega_max: 6.283185307179586
    max_samples: 50000
budget: {max_samples: 400000, max_iterations: 2000000, max_sequences: 10, candidates: 4}
