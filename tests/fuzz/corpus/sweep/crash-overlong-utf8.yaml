scenarios: [s.yaml, s.yaml]
combine: zip
seeds: {from: 0, to: 3}
max_attempts: 2
parameters:
  - {set: seed, name: same, values: [trusceAe, galser: [0, 100], coooooooooooàŒšooooooooount: 3, se, true]}
