# From a tilt on corner A back to grasp: roll down until the free corner B lands (a plastic
# impact, the jump map of the edge FN -> FF), then hold the block flat and bring it to rest.
kind: multi-mode
name: roll-back
description: From a 0.5 rad tilt on corner A at rest, roll back down through the impact of B into grasp, at rest
params: {}
start:
  combination: FN
  # corner A at x = -l_o on the palm surface; COM at A + R(0.5)(l_o, w_o)
  state: {x: -0.013908719290390061, y: 0.041970958876940564, theta: 0.5, vx: 0.0, vy: 0.0, omega: 0.0}
  palm: {x: 0.0, y: 0.0, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0}
goal:
  modes: [FF]
  state: {x: 0.0, y: 0.0325, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0}
  tolerance: [0.05, 0.05, 0.17453292519943295, 0.1, 0.1, 0.17453292519943295]
modes:
  roll:
    workspace: {x: [-0.06, 0.04], y: [0.0, 0.06], theta: [-0.2, 1.4], v_max: 0.5, omega_max: 8.0}
    max_samples: 20000
    accel_bounds: [10.0, 10.0, 50.0]
  grasp:
    workspace: {x: [-0.3, 0.3], y: [-0.3, 0.3], theta: [-3.141592653589793, 3.141592653589793], v_max: 0.5,
                omega_max: 6.283185307179586}
    max_samples: 50000
# budgets are counts (tree nodes, draws), so the same seed gives the same plan on any machine; a
# wall-time stop (time_s) may be added, and a result it ends says so (time_limited)
budget: {max_samples: 400000, max_iterations: 2000000, max_sequences: 10, candidates: 4}
# The default margins (friction 0.2, normal floor 0.05) and palm limits.  Before the landing's
# bridge stayed in its combination (issue 18) the margin left one seed in four unplanned within
# 15 s; now seeds 0-19 are planned with it (longest 1.8 s) and replay through the same jumps.
