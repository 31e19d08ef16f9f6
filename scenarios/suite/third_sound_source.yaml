# A third object, a bell (700 Hz) that has no corners to see (a white disc), on the right out of
# view. Key 0: the violin is new. The bell rings: the teacher names it, a new object (1.0): the
# robot turns to it, key 1 (heard only). The flute sounds on the far left: new (1.0), above the
# bell's exp(-3 s (1/30 + 1/10)) = 0.67: the robot turns to it, key 2. Three focus changes.
name: third_sound_source
model: ../../models/flute_violin.xml
seed: 1
sensors: {image: 640x480, frame_rate_hz: 10, quality: fast, multisamples: 4}
audio: {self_noise_dbfs: -60, motor_noise: true, head: sphere}
knowledge: ../flute_violin.knowledge.yaml
teacher:
  - {sound_hz: 262, name: violin}
  - {sound_hz: 525, name: flute}
  - {sound_hz: 700, name: bell}
objects:
  violin:
    body: violin
    position_cm: [27, -38, 183]
    sound: {preset: violin, level_db_spl: 70}
  flute:
    body: flute
    position_cm: [-123, -39, 183]
    sound: {preset: flute, level_db_spl: 70}
  bell:
    shape: disc
    size_cm: 12
    colour: white
    position_cm: [140, -20, 60]
    sound: {f0_hz: 700, harmonics: [1, 0.6, 0.4, 0.3, 0.2], level_db_spl: 70}
timeline:
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "0"
  - play: bell
  - wait: 1.5
  - stop: bell
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "1"
  - play: flute
  - wait: 1.5
  - stop: flute
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "2"
expect:
  focus_sequence: [violin, bell, flute]
  focus_changes: 3
  audio_error_deg: 5
