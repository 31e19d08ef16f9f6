scenarios: s.yaml
parameters:
  - {set: objects.violin.position_cm.0, random: {integer: [-1e19, 1e19], count: 3, seed: 1}}
