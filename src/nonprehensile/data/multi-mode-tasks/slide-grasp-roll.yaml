# The thesis's figure 7.1, first three steps: the block slides on both corners (LL), stops
# sliding (stick: the flow reaches the guard, the simulator bridges it while the palm
# coasts), is carried in grasp, then rolls about corner A (separation of B, taken by the
# input) up to the balance: the COM above the pivot, at rest relative to the palm.
kind: multi-mode
name: slide-grasp-roll
description: 'Thesis figure 7.1: slide (LL), stick into grasp, then roll about A up to the balance'
params: {}
start:
  combination: LL
  state: {x: 0.02, y: 0.0325, theta: 0.0, vx: -0.2, vy: 0.0, omega: 0.0}
  palm: {x: 0.0, y: 0.0, theta: -0.3, vx: 0.0, vy: 0.0, omega: 0.0}
goal:
  modes: [FN]
  # corner A at x = -l_o on the palm, the COM above it: theta = atan2(l_o, w_o)
  # (the pivot is wherever the slide left corner A: any x on the palm)
  state: {x: -0.0255, y: 0.044007352146263896, theta: 0.8478169733934057, vx: 0.0, vy: 0.0, omega: 0.0}
  tolerance: [0.05, 0.01, 0.05, 0.1, 0.1, 0.3]
through: [grasp]
via:
  # roll from a calm grasp: the block (and the palm) nearly at rest, anywhere near the start
  - edge: FF->FN
    state: {x: 0.0, y: 0.0, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0}
    tolerance: [0.15, 0.15, 0.17453292519943295, 0.1, 0.1, 0.17453292519943295]
modes:
  slide:
    workspace: {x: [-0.09, 0.09], y: [0.0, 0.1], theta: [-0.5, 0.5], v_max: 0.5, omega_max: 3.0}
    max_samples: 20000
    coef: 0.1
    accel_bounds: [10.0, 10.0, 50.0]
  grasp:
    # the palm spins while the block slides (two-point sliding needs it): room to slow it down
    workspace: {x: [-0.35, 0.35], y: [-0.35, 0.35], theta: [-3.141592653589793, 3.141592653589793], v_max: 0.5,
                omega_max: 12.0}
    max_samples: 50000
  roll:
    workspace: {x: [-0.08, 0.08], y: [0.0, 0.08], theta: [-0.2, 1.4], v_max: 0.5, omega_max: 8.0}
    max_samples: 20000
    accel_bounds: [10.0, 10.0, 50.0]
# budgets are counts (tree nodes, draws), so the same seed gives the same plan on any machine; a
# wall-time stop (time_s) may be added, and a result it ends says so (time_limited)
budget: {max_samples: 400000, max_iterations: 2000000, max_sequences: 10, candidates: 4}
