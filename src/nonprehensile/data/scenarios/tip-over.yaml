name: tip-over
description: >
  A horizontal palm accelerates along +x. Below g*l_o/w_o = 4.344 m/s^2 the block is held
  (FF); at 5 m/s^2 it tips counterclockwise about its left corner A (FF -> FN). When the palm
  stops accelerating it falls back and rocks to rest with plastic impacts (-> FF).
params: {}
initial:
  object: {rest_on: flat, x: 0.0}
inputs:
  times: [0.0, 0.05, 0.2]
  values: [[4.0, 0.0, 0.0], [5.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
duration: 1.0
expect:
  first_event: [FF, FN]
  final_combination: FF
