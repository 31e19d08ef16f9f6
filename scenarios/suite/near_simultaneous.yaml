# The violin (262 Hz, in view) and the flute (525 Hz, almost its octave, out of view) start
# 0.15 s apart. Key 0: the violin is new. The violin's onset keeps it (the only object then); the
# flute's onset makes a new object (1.0) above the violin's max(value, 0.6) < 0.98: the robot turns
# to the flute, key 1, and stays there when both stop (offsets draw nothing), key 2. Two focus
# changes.
name: near_simultaneous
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
  - play: violin
  - wait: 0.15
  - play: flute
  - wait: 1.5
  - key: "1"
  - stop: violin
  - stop: flute
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "2"
expect:
  focus_sequence: [violin, flute, flute]
  focus_changes: 2
  audio_error_deg: 5
