# How does the flute's depth change the result, with and without every frame processed?
# (docs/sweeps.md, "A worked example"; README.md). Two seeds per combination: replicates.
name: flute depth and every frame
scenarios: [../scenarios/flute_violin.yaml]
seeds: [1, 2]
flags: {size: 320x240}
parameters:
  - {set: objects.flute.position_cm.2, name: flute_depth_cm, values: [150, 220]}
  - {flag: every_frame, values: [false, true]}
