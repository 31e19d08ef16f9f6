model: scene.xml
objects:
  violin: {body: violin, position_cm: [27, -38, 183], sound: violin}
timeline:
  - wait: 0.5
  - key: "0"
expect: {focus_sequence: [violin]}
