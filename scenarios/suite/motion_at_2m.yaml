# Motion is judged against the localisation's uncertainty (docs/attention.md): at rest never, a
# 10 cm move at 2 m always. Key 0: the violin (2 m) is new. The flute slides in from the left and
# is new at its first whole sighting (1.0): the robot turns to it; the violin stays in view,
# now seen from another pose: at rest, no motion. Key 1 after the turn, key 2 4 s later (the
# flute's value down to about exp(-5 s (1/30 + 1/10)) = 0.51; a false motion of the violin, 0.6,
# would have taken the focus). The violin moves 10 cm left: a motion (0.6) above the flute: the
# robot turns to it, key 3. Three focus changes.
name: motion_at_2m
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
    position_cm: [20, -38, 200]
    sound: {preset: violin, level_db_spl: 70}
  flute:
    body: flute
    position_cm: [-200, -39, 200]
    sound: {preset: flute, level_db_spl: 70}
timeline:
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "0"
  - move: {object: flute, to_cm: [-35, -39, 200], speed_cm_s: 50}
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "1"
  - wait: 4
  - key: "2"
  - move: {object: violin, by_cm: [-10, 0, 0], speed_cm_s: 10}
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "3"
expect:
  focus_sequence: [violin, flute, flute, violin]
  focus_changes: 3
  vision_error_cm: 5
