# The flute/violin scenario of Sect. 8.5 (Table 1; docs/architecture.md), played headless by
# `avsa run scenarios/flute_violin.yaml --out DIR`. docs/scenario-format.md explains every field.
name: flute_violin
model: scene.xml        # the scene: robot, room, the two plates (mocap bodies)
seed: 1
sensors:
  image: 640x480                          # per camera
  frame_rate_hz: 10
  quality: fast                           # fast | best
  multisamples: 4                         # anti-aliasing: edges blurred as by a lens
audio:
  self_noise_dbfs: -60
  motor_noise: true
  head: sphere
knowledge: knowledge.yaml
teacher:                                  # answers for what the knowledge does not cover
  - {sound_hz: 262, name: violin}
  - {sound_hz: 525, name: flute}
objects:                                  # start positions: report frame, cm (x right, y up, z forward)
  violin:
    body: violin
    position_cm: [27, -38, 183]
    sound: {preset: violin, level_db_spl: 70}
  flute:
    body: flute
    position_cm: [-123, -39, 183]         # outside the field of view at the start
    sound: {preset: flute, level_db_spl: 70}
timeline:
  # t = 0: the violin is visible on the right; recognised, the robot turns to it.
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "0"
  # t = 1: the violin plays (audio and vision events).
  - play: violin
  - wait: 1.5
  - key: "1"
  - stop: violin
  - wait: 0.5
  # t = 1.1 .. 2: the violin moves 50 cm left; the robot follows it.
  - move: {object: violin, by_cm: [-50, 0, 0], speed_cm_s: 20}
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "2"
  # t = 3: the invisible flute plays; the robot turns to the sound, then sees and centres it.
  - play: flute
  - wait: 1.5
  - stop: flute
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "3"
  # t = 4: the violin moves another 40 cm left and comes into view; the flute keeps the focus.
  - move: {object: violin, by_cm: [-40, 0, 0], speed_cm_s: 40}
  - wait: 0.3
  - key: "4"
  # t = 5: attention is updated: the moving violin wins over the habituated flute (about 2 s
  # after the violin stopped); the robot turns to it.
  - wait: 2.0
  - wait_settled: {timeout_s: 10, still_s: 0.3}
  - key: "5"
  # t = 6: the flute plays again and wins the focus back.
  - play: flute
  - wait: 1.0
  - key: "6"
  - stop: flute
  - wait_settled: {timeout_s: 10, still_s: 0.5}
expect:
  focus_sequence: [violin, violin, violin, flute, flute, violin, flute]
  audio_error_deg: 5
  vision_error_cm: 5
