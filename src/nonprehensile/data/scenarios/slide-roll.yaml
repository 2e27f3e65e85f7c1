name: slide-roll
description: >
  The block leans 0.3 rad on corner A; the palm pulls away along -x at 12 m/s^2 and the
  pivot corner slides to the right on the palm while the block rolls (FN -> RN).
params: {}
initial:
  object: {rest_on: A, x: 0.0, theta: 0.3}
inputs:
  times: [0.0, 0.01]
  values: [[0.0, 0.0, 0.0], [-12.0, 0.0, 0.0]]
duration: 0.08
expect:
  first_event: [FN, RN]
  visits: [RN]
