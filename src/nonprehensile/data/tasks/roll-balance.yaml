# The start and the goal states: corner A (face 0's (-l_o, -w_o)) on the palm surface y_M = w_m at x = -l_o, the
# COM at A + R(theta)(l_o, w_o) for the default block (l_o = 0.0255, w_o = 0.0225, w_m = 0.01);
# the goal's theta is the balance angle atan2(l_o, w_o), the COM above the pivot.  Written with
# every digit (repr), so the task is the same bit for bit as the computed one.
name: roll-balance
description: Roll (FN, pivot on corner A) from a 0.3 rad tilt at rest up to the balance
  angle atan(l_o/w_o) = 0.848 rad at rest (COM above the pivot)
mode: roll
combination: FN
params: {}
start:
  x: -0.0077881241771771866
  y: 0.039030836275190293
  theta: 0.3
  vx: 0.0
  vy: 0.0
  omega: 0.0
goal:
  x: -0.0255
  y: 0.044007352146263896
  theta: 0.8478169733934057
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
max_samples: 20000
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
- 0.01
- 0.01
- 0.05
- 0.1
- 0.1
- 0.3
workspace:
  x:
  - -0.06
  - 0.02
  y:
  - 0.0
  - 0.06
  theta:
  - 0.0
  - 1.4
  v_max: 0.5
  omega_max: 8.0
accel_bounds:
- 10.0
- 10.0
- 50.0
accel_center:
- 0.0
- 0.0
- 0.0
n_check: 4
