# The scenario suite as a sweep (docs/sweeps.md): CI runs it with the local executor at
# 320 x 240 without video (tests/tools/CMakeLists.txt, ScenarioSuite.EveryJobPasses), and every
# job must meet its scenario's own expectations, each derived in the scenario's comments from
# the rules of docs/attention.md before it was run. Each scenario runs with its own seed; the
# flute/violin scenario's seeds 1 to 10 are suite_seeds.sweep.yaml. A scenario that fails waits
# in suite/pending/, saying why, and joins this list when it passes.
name: suite
scenarios:
  - flute_violin.yaml
  - suite/mirrored.yaml
  - suite/shifted.yaml
  - suite/taught.yaml
  - suite/silence_after.yaml
  - suite/frame_rate_5hz.yaml
  - suite/frame_rate_30hz.yaml
  - suite/depth_1m.yaml
  - suite/depth_2m5.yaml
  - suite/depth_3m.yaml
  - suite/octave_pair.yaml
  - suite/fifth_pair.yaml
  - suite/long_silences.yaml
  - suite/third_sound_source.yaml
  - suite/source_behind.yaml
  - suite/new_object_moves_into_view.yaml
  - suite/re_onsets.yaml
  - suite/motion_at_2m.yaml
  - suite/background_noise.yaml
  - suite/near_simultaneous.yaml
  - suite/reverberant_room.yaml
  - suite/real_room.yaml
  - suite/sound_while_turning.yaml
  - suite/camera_noise.yaml
  - suite/camera_noise_heavy.yaml
  - suite/talker_and_violin.yaml
  - suite/clap_draws_attention.yaml
  - flute_violin_room.yaml
  - suite/room_evening_light.yaml
  - suite/concurrent_motion_and_sound.yaml
  - suite/start_turned_away.yaml
  - suite/turned_plates.yaml
  - suite/teacher_by_shape.yaml
  - suite/instrument_and_speech.yaml
flags: {size: 320x240, no_video: true}
