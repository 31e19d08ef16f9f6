# Heavy sensor noise (photon noise 0.5 x level: about 10 grey levels on the bright wall). It
# waited in suite/pending/ while noise of that level put C_avg^all above T_C = 10 all over the
# wall, so that contour following chained the square's corners to the triangle's through the
# noise and the violin was lost after the turn to the flute. Graph extraction now raises T_C to
# twice and the stop threshold T to 1.5 times the image's noise level (the median of C_avg^all,
# 1.02 x the noise's standard deviation; docs/vision.md, "Noise"): the plates' edges, some 100
# grey levels high, stay edges and the noise makes none.
# The flute/violin scenario through a camera sensor: exposure, read and photon noise, motion
# blur while the cameras rotate. The rules decide the foci from events, and vision events
# come when the robot stops (no blur then); noise of 6 to 9 grey levels makes no corner (a
# corner needs about 30 grey levels of contrast, T_E = 20) and a dark plate on the light wall
# keeps more than 100 grey levels of contrast at 0.8 exposure. So the foci are the flute/violin
# scenario's (Table 1), by the same rules (docs/attention.md): t0 the violin is new; t1 its
# onset; t2 its motion; t3 the flute is new by its sound; t4 the violin's first motion into view
# (0.6) does not beat the flute (0.69); t5 its second motion (0.6) beats the flute (0.54); t6 the
# flute's onset (0.6) beats the violin (0.49). Four focus changes.
name: camera_noise_heavy
model: ../../models/flute_violin.xml     # the scene: robot, room, the two plates (mocap bodies)
seed: 1
sensors:
  image: 640x480                          # per camera
  frame_rate_hz: 10
  quality: fast                           # fast | best
  multisamples: 4                         # anti-aliasing: edges blurred as by a lens
  # A camera sensor (docs/rendering.md): 20 % less light, read noise 3 grey levels, photon
  # noise 0.5 x level (about 6 to 9 grey levels of noise on this scene), and a 20 ms exposure
  # that blurs the images while the head turns.
  camera: {exposure: 0.8, read_noise: 3, shot_noise: 0.5, exposure_time_s: 0.02}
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
