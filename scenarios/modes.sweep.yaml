# The flute/violin scenario processed every way (docs/attention.md): event mode and every
# frame, 320 x 240 and 640 x 480, cameras at 5, 10, 15 and 30 Hz (16 jobs, about 3.5 minutes on
# 2 cores; CI runs it, tests/tools/CMakeLists.txt, ScenarioSuite.EveryProcessingModePasses). The
# rules make the foci independent of when vision events come: every job must give Table 1's
# sequence with four focus changes and meet the scenario's direction and centre bounds.
name: modes
scenarios:
  - flute_violin.yaml
combine: grid
flags: {no_video: true}
parameters:
  - flag: size
    values: [320x240, 640x480]
  - flag: frame_rate
    values: [5, 10, 15, 30]
  - flag: every_frame
    values: [false, true]
