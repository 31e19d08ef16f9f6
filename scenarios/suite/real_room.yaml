# The flute/violin scenario in a room as a real one sounds (docs/acoustics.md, "Room"): image
# sources to order 12 with octave-band surfaces (plastered walls, a carpeted floor, an
# absorbing ceiling), air absorption (20 C, 50 %) and the late tail. Eyring's reverberation
# time is about 1.1 s at 125 Hz, 0.6 s at 250 Hz (the violin's fundamental) and 0.26 s at 1 kHz;
# Arau-Puchades', which the tail decays with (the absorption is on the floor and the ceiling),
# about 1.8, 1.2 and 0.5 s.
# The expected foci are the flute/violin scenario's (Table 1), by the same rules (docs/attention.md):
# t0 the violin is new (strong, 1.0); t1 its onset keeps it (the only object); t2 its motion keeps it;
# t3 the flute is new by its sound (1.0 > the violin's 0.6 at most); t4 the violin's first motion
# into view gives 0.6 against the flute's exp(-2.8 s (1/30 + 1/10)) = 0.69: the flute stays; t5 the
# violin's second motion (0.6) beats the flute's exp(-4.8 s (1/30 + 1/10)) = 0.53; t6 the flute's
# onset (0.6), 1 s after the violin came to rest, beats the violin, attended since its last
# motion about 1.5 s before (0.6 exp(-1.5 s (1/30 + 1/10)) = 0.49).
# Four focus changes: none -> violin -> flute -> violin -> flute.
# The direction bound is the scenario's 5 degrees, as in the shoebox of order 3: an onset's
# direction is the median of its frames' directions (docs/audition.md), and the reflections
# and the tail are weaker than the direct sound at these distances (about 1.9 m).
name: real_room
model: ../../models/flute_violin.xml        # the scene: robot, room, the two plates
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
  room:
    max_order: 12
    absorption:
      walls: [0.02, 0.02, 0.03, 0.04, 0.05, 0.05, 0.05]     # plaster
      floor: [0.08, 0.24, 0.57, 0.69, 0.71, 0.73, 0.73]     # carpet on felt
      ceiling: [0.30, 0.45, 0.60, 0.70, 0.75, 0.80, 0.80]   # mineral-fibre tiles
    air: {temperature_c: 20, humidity_percent: 50}
    late_tail: true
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
  focus_changes: 4
  audio_error_deg: 5
  vision_error_cm: 5
