# The flute/violin scenario processed every way (docs/attention.md): event mode and every
# frame, 320 x 240 and 640 x 480, cameras at 5, 10, 15 and 30 Hz (16 jobs, about 3.5 minutes on
# 2 cores; CI runs it, tests/tools/CMakeLists.txt, ScenarioSuite.EveryProcessingModePasses). The
# rules make the foci independent of when vision events come: every job must give Table 1's
# sequence with four focus changes and meet the scenario's direction and centre bounds.
#
# The centre bound follows the resolution (docs/scenario-format.md): half a pixel of disparity
# at the farthest object, the flute 2.2 m from the cameras, z^2 / (2 f B) with B = 6.5 cm: 4.7 cm
# at 640 x 480 (f = 785 px; the scenario's own bound is 5 cm) and 9.5 cm at 320 x 240 (f = 392.5
# px), where every frame gives 65 to 100 localisations of the flute's 10 cm triangle (18 px a
# side there).
name: modes
scenarios:
  - flute_violin.yaml
combine: zip
flags: {no_video: true}
parameters:
  - flag: size
    values: [320x240, 320x240, 320x240, 320x240, 320x240, 320x240, 320x240, 320x240,
             640x480, 640x480, 640x480, 640x480, 640x480, 640x480, 640x480, 640x480]
  - flag: frame_rate
    values: [5, 5, 10, 10, 15, 15, 30, 30, 5, 5, 10, 10, 15, 15, 30, 30]
  - flag: every_frame
    values: [false, true, false, true, false, true, false, true,
             false, true, false, true, false, true, false, true]
  - set: expect.vision_error_cm
    name: vision_bound_cm
    values: [9.5, 9.5, 9.5, 9.5, 9.5, 9.5, 9.5, 9.5, 5, 5, 5, 5, 5, 5, 5, 5]
