# A sound that starts while the robot turns. Key 0: the violin is new. The flute sounds out of
# view on the left: new (1.0), the robot turns to it; 0.3 s later, with the motors running, the
# violin plays: its onset gives it max(value, 0.6), below the flute's 1.0 - 0.02: the focus stays
# on the flute, key 1, and after both stop, key 2. Two focus changes.
name: sound_while_turning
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
  - play: flute
  - wait: 0.3
  - play: violin
  - wait: 1.5
  - key: "1"
  - stop: flute
  - stop: violin
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "2"
expect:
  focus_sequence: [violin, flute, flute]
  focus_changes: 2
  audio_error_deg: 5
