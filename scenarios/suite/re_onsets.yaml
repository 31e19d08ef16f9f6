# A sound that breaks up. Key 0: the violin is new; it holds the focus for about 6 s, down to
# exp(-6 s (1/30 + 1/10)) = 0.45. The flute sounds out of view: new (1.0), the robot turns to it,
# key 1. The violin then plays three notes, each 0.8 s with 0.25 s of silence between: the first
# onset gives it max(0.41, 0.6) = 0.6 against the flute's exp(-2.8 s (1/30 + 1/10)) = 0.69: no
# switch. The two re-onsets come back within 0.5 s from the
# same direction: the same sound, no stimulus (property (c)); counted as onsets, the last (the
# flute then at exp(-4.9 s (1/30 + 1/10)) = 0.52) would have turned the robot. Key 2: the flute.
# Two focus changes.
name: re_onsets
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
    position_cm: [27, -38, 183]
    sound: {preset: violin, level_db_spl: 70}
  flute:
    body: flute
    position_cm: [-123, -39, 183]
    sound: {preset: flute, level_db_spl: 70}
timeline:
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "0"
  - wait: 5
  - play: flute
  - wait: 1.5
  - stop: flute
  - key: "1"
  - wait: 1.3
  - play: violin
  - wait: 0.8
  - stop: violin
  - wait: 0.25
  - play: violin
  - wait: 0.8
  - stop: violin
  - wait: 0.25
  - play: violin
  - wait: 0.8
  - stop: violin
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "2"
expect:
  focus_sequence: [violin, flute, flute]
  focus_changes: 2
