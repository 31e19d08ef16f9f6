# A silent object that moves into view. Key 0: the violin is new. 4 s later the flute, silent,
# slides in from the left: at its first whole sighting it is a new object (1.0) against the
# violin's exp(-4.5 s (1/30 + 1/10)) = 0.55: the robot turns to it, key 1. Two focus changes.
name: new_object_moves_into_view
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
    position_cm: [-150, -39, 183]
    sound: {preset: flute, level_db_spl: 70}
timeline:
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "0"
  - wait: 4
  - move: {object: flute, to_cm: [-30, -39, 183], speed_cm_s: 40}
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "1"
expect:
  focus_sequence: [violin, flute]
  focus_changes: 2
  vision_error_cm: 5
