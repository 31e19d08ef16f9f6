# The scenario suite as a sweep (docs/sweeps.md): CI runs it with the local executor at
# 320 x 240 without video (tests/tools/CMakeLists.txt, ScenarioSuite.EveryJobPasses), and every
# job must meet its scenario's own expectations. The flute/violin scenario's expected focus
# sequence is the paper's Table 1; the seeds change the sensor noise only, so each must give it.
# Scenarios added to the suite go into `scenarios`.
name: suite
scenarios:
  - flute_violin.yaml
seeds: {from: 1, to: 10}
flags: {size: 320x240, no_video: true}
