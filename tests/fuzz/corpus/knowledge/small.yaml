sounds:
  - {name: a, f0_hz: 440, tolerance: 0.1, harmonics: [1, 2, 3]}
shapes:
  - {name: sq, vertices: [[0, 0], [1, 0], [1, 1], [0, 1]], edges: [[0, 1], [1, 2], [2, 3], [3, 0]]}
objects:
  - {name: thing, shape: sq, sound: a}
