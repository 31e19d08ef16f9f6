# A source far outside the field of view: the flute 75 degrees to the left, almost beside the
# robot. Key 0: the violin is new. The flute sounds: new (1.0); the robot turns (body and neck)
# toward it, key 1, and stays when it stops, key 2. Two focus changes.
name: source_behind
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
    position_cm: [-177, -39, 47]
    sound: {preset: flute, level_db_spl: 70}
timeline:
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "0"
  - play: flute
  - wait: 2.0
  - key: "1"
  - stop: flute
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "2"
expect:
  focus_sequence: [violin, flute, flute]
  focus_changes: 2
  audio_error_deg: 5
