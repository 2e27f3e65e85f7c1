name: tilted-slide
description: >
  Two-point sliding needs the palm to rotate (docs/model.md, two-point sliding: mu*w_o/l_o = 1.32 > 1).
  The palm is tilted at -0.3 rad; from t = 0.02 s it accelerates 12 m/s^2 along its own
  x-axis while spinning up at 150 rad/s^2, and the block slides flat to the left (FF -> LL).
params: {}
initial:
  object: {rest_on: flat, x: 0.0}
  palm: {theta: -0.3}
inputs:
  times: [0.0, 0.02]
  values: [[0.0, 0.0, 0.0], [11.4640, -3.5462, 150.0]]
duration: 0.05
expect:
  first_event: [FF, LL]
