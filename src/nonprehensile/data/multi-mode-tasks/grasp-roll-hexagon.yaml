# Written by tools/write_shape_tasks.py from the shape's geometry (planning/tasks/shapes.py);
# the states with a corner on the palm carry every digit. Edit the tool, not this file.
kind: multi-mode
name: grasp-roll-hexagon
description: 'Thesis 8.3 with the built-in hexagon: grasp from rest, then roll about face 0''s corner A up to the
  balance 0.5236 rad (COM above the pivot)'
params:
  polygon: {name: hexagon}
start:
  combination: FF
  state: {x: 0.0, y: 0.0, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0}
  x_on_palm: 0.0
goal:
  modes: [FN]
  state: {x: -0.014860567888375994, y: 0.039721135776751994, theta: 0.5235987755982988, vx: 0.0, vy: 0.0, omega: 0.0}
  tolerance: [0.01, 0.01, 0.05, 0.1, 0.1, 0.3]
via:
- edge: FF->FN
  state: {x: -0.1, y: 0.05, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0}
  tolerance: [0.05, 0.05, 0.17453292519943295, 0.1, 0.1, 0.17453292519943295]
modes:
  grasp:
    workspace:
      x: [-0.35, 0.15]
      y: [-0.15, 0.35]
      theta: [-3.141592653589793, 3.141592653589793]
      v_max: 0.3
      omega_max: 3.141592653589793
    max_samples: 50000
    accel_bounds: [10.0, 10.0, 100.0]
  roll:
    workspace:
      x: [-0.05, 0.025]
      y: [0.0, 0.06]
      theta: [-0.201, 1.037]
      v_max: 0.5
      omega_max: 8.0
    max_samples: 20000
    tolerance: [0.01, 0.01, 0.05, 0.1, 0.1, 0.3]
    accel_bounds: [10.0, 10.0, 50.0]
budget: {max_samples: 400000, max_iterations: 2000000, max_sequences: 10, candidates: 4}
palm_limits:
  speed: 1.5
  angular_speed: 2.0
  reach:
    center: [-0.25, -0.17]
    radius: 0.37
    point: [-0.1, 0.0]
margins: {friction: 0.1, normal_floor: 0.05}
