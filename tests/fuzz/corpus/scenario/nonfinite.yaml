model: scene.xml
objects:
  a: {position_cm: [.nan, 0, 1]}
timeline:
  - wait: .inf
