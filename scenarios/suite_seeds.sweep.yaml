# The flute/violin scenario with seeds 1 to 10 (docs/sweeps.md): the seeds change the sensor
# noise only, so each must give Table 1's foci. Run in CI beside suite.sweep.yaml.
name: suite_seeds
scenarios:
  - flute_violin.yaml
seeds: {from: 1, to: 10}
flags: {size: 320x240, no_video: true}
