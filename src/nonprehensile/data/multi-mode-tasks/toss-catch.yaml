# Toss and catch: from rest in grasp, throw the block up (both normal forces reach zero when
# the palm brakes harder than gravity: separation of A and B, taken by the input), fly, and catch
# it flat (the landing impacts, the block rocking until it settles), then bring it to rest.
kind: multi-mode
name: toss-catch
description: From rest in grasp, toss the block into free flight, catch it back into grasp and bring it to rest
params: {}
start:
  combination: FF
  state: {x: 0.0, y: 0.0, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0}
  x_on_palm: 0.0
goal:
  modes: [FF]
  state: {x: 0.0, y: 0.05, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0}
  tolerance: [0.05, 0.05, 0.17453292519943295, 0.1, 0.1, 0.17453292519943295]
through: [free-flight]
via:
  # the release: the block 5 cm up the incline and rising at 0.3 m/s
  - edge: FF->NN
    state: {x: 0.0, y: 0.05, theta: 0.0, vx: 0.0, vy: 0.3, omega: 0.0}
    tolerance: [0.05, 0.05, 0.17453292519943295, 0.1, 0.1, 0.17453292519943295]
modes:
  grasp:
    workspace: {x: [-0.3, 0.3], y: [-0.3, 0.3], theta: [-3.141592653589793, 3.141592653589793], v_max: 0.5,
                omega_max: 3.141592653589793}
    max_samples: 50000
  free-flight:
    workspace: {x: [-0.1, 0.1], y: [0.0, 0.2], theta: [-0.5, 0.5], v_max: 1.0, omega_max: 4.0}
    max_samples: 20000
    accel_bounds: [10.0, 10.0, 50.0]
# budgets are counts (tree nodes, draws), so the same seed gives the same plan on any machine; a
# wall-time stop (time_s) may be added, and a result it ends says so (time_limited)
budget: {max_samples: 400000, max_iterations: 2000000, max_sequences: 10, candidates: 4}
