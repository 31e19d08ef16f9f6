name: grid
scenarios: s.yaml
seeds: [1, 2]
flags: {size: 320x240, until_key: "0"}
parameters:
  - {set: objects.violin.position_cm.2, values: [150, 220]}
  - {flag: frame_rate, range: {from: 5, to: 15, step: 5}}
