# A sound without pitch draws attention: a short burst of noise (a clap, 40 ms with its ramps)
# from a white disc on the right, out of view, where the map has no object.
# Key 0: the violin's square is visible: new (strong, 1.0); the robot turns to it.
# Key 1: the burst is heard 1 s later from about 40 degrees right: no pitch, no object in its
# direction, so a new object "sound 1" there (strong, 1.0, above the violin's decayed value):
# the robot turns to it. The disc has no corners to recognise: the focus stays there.
# Two focus changes: none -> violin -> sound 1.
name: clap_draws_attention
model: ../../models/flute_violin.xml
seed: 1
sensors: {image: 640x480, frame_rate_hz: 10, quality: fast, multisamples: 4}
audio: {self_noise_dbfs: -60, motor_noise: true, head: sphere}
knowledge: ../flute_violin.knowledge.yaml
objects:
  violin:
    body: violin
    position_cm: [27, -38, 183]
    sound: {preset: violin, level_db_spl: 70}
  clapper:
    shape: disc
    size_cm: 10
    colour: white
    position_cm: [150, -20, 180]
    sound: {noise: white, level_db_spl: 75}
timeline:
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "0"
  - wait: 1.0
  - play: clapper
  - wait: 0.02
  - stop: clapper
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "1"
expect:
  focus_sequence: [violin, sound 1]
  focus_changes: 2
