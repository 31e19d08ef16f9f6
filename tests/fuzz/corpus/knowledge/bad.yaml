sounds: {a: 1}
shapes:
  - {name: s, vertices: [[0, 0], [0, 0]], edges: [[0, 5e300]]}
