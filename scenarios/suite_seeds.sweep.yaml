# The flute/violin scenario with seeds 1 to 10 (docs/sweeps.md): the seeds change the sensor
# noise only, so each must give Table 1's foci. Run in CI beside suite.sweep.yaml.
name: suite_seeds
scenarios:
  - flute_violin.yaml
seeds: {from: 1, to: 10}
flags: {size: 320x240, no_video: true}
# The centre bound at this size: the scenario's 5 cm is for 640 x 480; at 320 x 240 half a pixel
# of disparity is 7 cm of depth at 2 m (docs/scenario-format.md), 5.9 cm at the plates' 1.83 m,
# which a single localisation while the head turns may reach.
parameters:
  - {set: expect.vision_error_cm, name: vision_bound_cm, values: [6]}
