# The flute/violin scenario processed every way (docs/attention.md): event mode and every
# frame, 320 x 240 and 640 x 480, cameras at 5, 10, 15 and 30 Hz (16 jobs, about 3 minutes on
# 2 cores; not in CI). The rules make the foci independent of when vision events come: all 16
# give Table 1's sequence with four focus changes. Two of the 16 still fail the 5 cm bound on
# stereo centres (320 x 240, every frame, 5 and 30 Hz: 5.9 and 6.0 cm for the 10 px flute; half
# a pixel of disparity is 7 cm there), which waits for the sub-pixel stereo of issue #16.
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
