# The start and the goal states: corner A (face 0's (-l_o, -w_o)) on the palm surface y_M = w_m, the COM at
# A + R(theta)(l_o, w_o) for the default block (l_o = 0.0255, w_o = 0.0225, w_m = 0.01), corner A
# slipping left at 0.1 m/s (COM velocity (v_A, 0) + omega J R(theta)(l_o, w_o) with omega = 0);
# start at x_A = -l_o, goal at x_A = -l_o - 0.01.  Every digit written (repr).
name: slide-roll
description: 'Slide-roll (LN): tilted 0.3 rad on corner A, which slides left at 0.1
  m/s; slide it 1 cm further left while tilting up to 0.4 rad'
mode: slide-roll
combination: LN
params: {}
start:
  x: -0.0077881241771771866
  y: 0.039030836275190293
  theta: 0.3
  vx: -0.1
  vy: 0.0
  omega: 0.0
goal:
  x: -0.020774857354871064
  y: 0.0406540400939355
  theta: 0.4
  vx: -0.1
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
max_samples: 30000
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
- 0.005
- 0.005
- 0.05
- 0.15
- 0.15
- 1.0
workspace:
  x:
  - -0.09
  - 0.09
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
# A slide-roll's sliding corner keeps its normal force above 2 % of the weight, not the default
# 5 %: at 5 % (and at 3 %) one seed in four solved within 40 000 samples; with the palm
# limits it needs up to ~26 000 samples (30 000 here, 12 000 before).
margins:
  friction: 0.2
  normal_floor: 0.02
