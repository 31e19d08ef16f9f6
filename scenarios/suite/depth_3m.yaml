# Depth 3 m: the violin ahead on the right, the flute out of view on the left at the same
# depth. Rules of docs/attention.md: key 0: the violin is new (strong, 1.0). The flute sounds: new
# by its sound (1.0, above the violin's exp(-dt (1/30 + 1/10)) < 0.98 after the first second): the
# robot turns to it, key 1. 8 s of silence: no stimulus, the focus stays (key 2), although the
# flute habituates. The violin plays: an onset sets it to max(value, 0.6) = 0.6 against the
# flute's exp(-10 s (1/30 + 1/10)) = 0.26: the robot turns back (key 3) and sees the violin at rest
# from a new pose, which is no motion. Three focus changes.
# No bound on the stereo error here: at 3 m and 320 x 240 one pixel of disparity is
# 36 cm of depth.
name: depth_3m
model: ../../models/flute_violin.xml
seed: 1
sensors: {image: 640x480, frame_rate_hz: 10, quality: fast, multisamples: 4}
audio: {self_noise_dbfs: -60, motor_noise: true, head: sphere}
knowledge: ../flute_violin.knowledge.yaml
teacher:
  - {sound_hz: 262, name: violin}
  - {sound_hz: 525, name: flute}
objects:
  violin:
    body: violin
    position_cm: [36, -60, 300]
    sound: {preset: violin, level_db_spl: 70}
  flute:
    body: flute
    position_cm: [-180, -60, 300]
    sound: {preset: flute, level_db_spl: 70}
timeline:
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "0"
  - play: flute
  - wait: 1.5
  - stop: flute
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "1"
  - wait: 8
  - key: "2"
  - play: violin
  - wait: 1.5
  - stop: violin
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "3"
expect:
  focus_sequence: [violin, flute, flute, violin]
  focus_changes: 3
  audio_error_deg: 5
