name: toss-and-land
description: >
  The palm drops faster than gravity (ydd_m = -6 < -g = -3.83 m/s^2): the block leaves it
  (FF -> NN); the palm then brakes, the block lands flat with a plastic impact (NN -> FF).
params: {}
initial:
  object: {rest_on: flat, x: 0.0}
inputs:
  times: [0.0, 0.05, 0.15, 0.225]
  values: [[0.0, 0.0, 0.0], [0.0, -6.0, 0.0], [0.0, 8.0, 0.0], [0.0, 0.0, 0.0]]
duration: 0.6
expect:
  first_event: [FF, NN]
  final_combination: FF
  visits: [NN]
