name: hexagon-roll
description: >
  A hexagon (the built-in 'hexagon' shape, 75 g) tipped 0.3 rad onto its left corner A of face 0
  and spun counterclockwise at 8 rad/s about A, on a still palm (A's velocity zero: the COM's
  velocity is omega times its offset from A, turned by 90 degrees). It rolls about A (FN),
  rolls over A onto face 1 with a plastic impact, rolls on over face 1's corner A onto face 2,
  and, too slow after the second impact (each keeps 0.419 of the energy) to roll over again,
  rocks to rest on face 2 (-> FF). It stays on the palm throughout.
params: {polygon: {name: hexagon}}
initial:
  object: {rest_on: A, x: 0.04, theta: 0.3, vx: -0.2318500, vy: 0.0527230, omega: 8.0}
inputs:
  times: [0.0]
  values: [[0.0, 0.0, 0.0]]
duration: 1.5
expect:
  first_event: [FN, FN]
  final_combination: FF
  visits: [FN, NF]
