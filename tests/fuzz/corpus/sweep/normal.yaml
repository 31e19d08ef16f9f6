scenarios: s.yaml
parameters:
  - {set: objects.violin.position_cm.0, random: {normal: [0, 20], count: 5, seed: 9}}
  - {set: objects.violin.position_cm.1, name: y, values: [-38, 0]}
