# The furnished room (models/flute_violin_room.xml, scenarios/flute_violin_room.yaml) in the
# evening: dimmer, warmer light from another direction, seen by a camera with gain and noise.
# Expected: Table 1's foci, by the same rules (docs/attention.md). What the light changes is the
# contrast, not the shapes: the black plates on the plastered wall keep about 100 grey levels
# at 0.55 x 1.5 of the light (a corner needs about 30, T_E = 20), and noise of 2 to 4 grey
# levels makes no corner (suite/camera_noise.yaml); the furniture stays unknown to the
# knowledge and the teacher, as in flute_violin_room.yaml. So: t0 the violin is new; t1 its
# onset; t2 its motion; t3 the flute is new by its sound; t4 the violin's first motion into view
# does not beat the flute; t5 its second motion does; t6 the flute's onset. Four focus changes.
name: room_evening_light
model: ../../models/flute_violin_room.xml   # the same plates in a furnished, textured room
seed: 1
sensors:
  image: 640x480                          # per camera
  frame_rate_hz: 10
  quality: fast                           # fast | best
  multisamples: 4                         # anti-aliasing: edges blurred as by a lens
  # An indoor camera in dim light: 1.5x gain, read noise 2 grey levels, photon noise 0.1 x level.
  camera: {exposure: 1.5, read_noise: 2, shot_noise: 0.1}
# Evening: the room's lights at 55 %, warmer (less blue), and from 60 degrees further left.
lighting: {scale: 0.55, rotate_deg: 60, tint: [1.0, 0.85, 0.65]}
audio:
  self_noise_dbfs: -60
  motor_noise: true
  head: sphere
knowledge: ../flute_violin.knowledge.yaml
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
  # t = 4: the violin moves another 30 cm left and comes into view on the right: a motion (0.6),
  # but the flute, attended since its onset at about 6 s, is still at about 0.69 (> 0.6 - 0.02):
  # the flute keeps the focus.
  - move: {object: violin, by_cm: [-30, 0, 0], speed_cm_s: 40}
  - wait: 0.3
  - key: "4"
  # t = 5: about 2 s later the violin moves the last 10 cm. The flute has faded and habituated
  # to about 0.53 (exp(-4.8 s (1/30 + 1/10))): the motion (0.6) wins; the robot turns to it.
  - wait: 1.5
  - move: {object: violin, by_cm: [-10, 0, 0], speed_cm_s: 10}
  - wait_settled: {timeout_s: 10, still_s: 0.3}
  - key: "5"
  # t = 6: 1 s later the flute plays again: its onset (0.6) against the violin, whose last
  # motion was about 1.5 s before (0.6 exp(-1.5 s (1/30 + 1/10)) = 0.49): the flute wins.
  - wait: 1.0
  - play: flute
  - wait: 1.0
  - key: "6"
  - stop: flute
  - wait_settled: {timeout_s: 10, still_s: 0.5}
expect:
  focus_sequence: [violin, violin, violin, flute, flute, violin, flute]
  focus_changes: 4                        # none -> violin -> flute -> violin -> flute
  audio_error_deg: 5
  vision_error_cm: 5
