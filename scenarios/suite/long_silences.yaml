# Events 20 s apart. Key 0: the violin is new. 20 s of silence: no stimulus, the focus stays
# (key 1). The flute sounds out of view: new (1.0): the robot turns to it (key 2). 20 s of silence
# (key 3: the flute, whose value has fallen to exp(-20 s (1/30 + 1/10)) = 0.07). The violin plays:
# an onset, max(value, 0.6) = 0.6, far above the flute: the robot turns back (key 4). Three focus
# changes.
name: long_silences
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
  - wait: 20
  - key: "1"
  - play: flute
  - wait: 1.5
  - stop: flute
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "2"
  - wait: 20
  - key: "3"
  - play: violin
  - wait: 1.5
  - stop: violin
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "4"
expect:
  focus_sequence: [violin, violin, flute, flute, violin]
  focus_changes: 3
  audio_error_deg: 5
  vision_error_cm: 5
