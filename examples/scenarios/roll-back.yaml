name: roll-back
description: >
  The block starts tilted by 0.2 rad on its left corner A, at rest on a still palm: it rolls
  back (FN), lands on B with a plastic impact, rocks and comes to rest flat (-> FF).
params: {}
initial:
  object: {rest_on: A, x: 0.0, theta: 0.2}
inputs:
  times: [0.0]
  values: [[0.0, 0.0, 0.0]]
duration: 0.6
expect:
  final_combination: FF
  visits: [FN]
