# Thesis 8.3: from rest in a static grasp, carry the block to a transition state, let it roll
# about corner A (separation of B, taken by the input) and balance it on A: the COM above the
# pivot, at rest relative to the palm.  The transition region is the thesis's "desired
# transition position" (the dashed outline of its figure 8.4).
kind: multi-mode
name: grasp-roll-8.3
description: 'Thesis 8.3: grasp from rest, then roll about corner A up to the balance (COM above the pivot)'
params: {}
start:
  combination: FF
  state: {x: 0.0, y: 0.0, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0}
  x_on_palm: 0.0
goal:
  modes: [FN]
  # corner A at x = -l_o on the palm, the COM above it: theta = atan2(l_o, w_o)
  state: {x: -0.0255, y: 0.044007352146263896, theta: 0.8478169733934057, vx: 0.0, vy: 0.0, omega: 0.0}
  tolerance: [0.01, 0.01, 0.05, 0.1, 0.1, 0.3]
via:
  - edge: FF->FN
    state: {x: -0.1, y: 0.05, theta: 0.0, vx: 0.0, vy: 0.0, omega: 0.0}
    tolerance: [0.05, 0.05, 0.17453292519943295, 0.1, 0.1, 0.17453292519943295]
modes:
  grasp:
    workspace: {x: [-0.35, 0.15], y: [-0.15, 0.35], theta: [-3.141592653589793, 3.141592653589793], v_max: 0.3,
                omega_max: 3.141592653589793}
    max_samples: 50000
    accel_bounds: [10.0, 10.0, 100.0]
  roll:
    workspace: {x: [-0.06, 0.02], y: [0.0, 0.06], theta: [-0.2, 1.4], v_max: 0.5, omega_max: 8.0}
    max_samples: 20000
    tolerance: [0.01, 0.01, 0.05, 0.1, 0.1, 0.3]
    accel_bounds: [10.0, 10.0, 50.0]
# budgets are counts (tree nodes, draws), so the same seed gives the same plan on any machine; a
# wall-time stop (time_s) may be added, and a result it ends says so (time_limited)
budget: {max_samples: 400000, max_iterations: 2000000, max_sequences: 10, candidates: 4}
# The palm stays where the default 3R arm (data/arm/3r.yaml) can follow it: its wrist, the palm's
# left end (-0.1, 0) in M, within 0.37 m of the arm's base (two 0.2 m links, 3 cm short of
# stretched), at most 1.5 m/s; turning at most 2 rad/s, so that the roll ends near the world's
# balance (palm -0.4 to -0.7 rad, |theta_m'| < 1.5 rad/s for seeds 0-5; at 15 rad/s the plans
# ended at -1.1 to -1.6 rad turning 3.7-5.4 rad/s, which the balance tail could not catch).
palm_limits:
  speed: 1.5
  angular_speed: 2.0
  reach: {center: [-0.25, -0.17], radius: 0.37, point: [-0.1, 0.0]}
# Friction margin 10 %, not the default 20 %: with 20 % three seeds in ten took 40-50 s (the roll's
# tree hardly grows from the transition: most inputs leave the reduced cone); with 10 % every
# seed of 0-9 is planned within 1.6 s and followed by the arm.  The closed-loop controller keeps
# the pivot under mu - 20 % (docs/control.md).
margins: {friction: 0.1, normal_floor: 0.05}
