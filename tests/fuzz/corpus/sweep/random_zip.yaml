scenarios: [s.yaml, s.yaml]
combine: zip
seeds: {from: 1, to: 3}
max_attempts: 2
parameters:
  - {set: seed, name: s, random: {integer: [0, 100], count: 3, seed: 4}}
  - {set: audio.level, random: {uniform: [0.5, 2.5], count: 3, seed: 1}}
  - {flag: every_frame, values: [true, false, true]}
