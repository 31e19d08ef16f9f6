# Motion and sound at once (a parallel timeline). Key 0: the violin, seen at the start, is new
# (1.0) and takes the focus. Then, side by side, the violin moves 40 cm left at 20 cm/s (2 s) and,
# 0.8 s into the move, the unseen flute plays for 1.5 s: its onset makes a new object (1.0)
# against the violin attended since t = 0 for about 1.3 s of settling plus 0.8 s, exp(-2.1 s (1/30
# + 1/10)) = 0.76, refreshed by its motion to at most max(0.76, 0.6): 1.0 > 0.76 + 0.02, the
# flute takes the focus (margin about 0.2) and the robot turns to its sound. Key 1 when the
# parallel has ended (the move, 2 s). After the robot settles the flute is seen and fused with
# its sound; the violin, if it comes back into view, is seen moved (0.6) against the flute's
# exp(-2 s (1/30 + 1/10)) = 0.77 or more: the flute keeps the focus. Key 2. Two focus changes.
name: concurrent_motion_and_sound
model: ../../models/flute_violin.xml
seed: 1
sensors: {image: 640x480, frame_rate_hz: 10, quality: fast, multisamples: 4}
audio: {self_noise_dbfs: -60, motor_noise: true, head: sphere}
knowledge: ../flute_violin.knowledge.yaml
teacher:
  - {sound_hz: 262, name: violin}
  - {sound_hz: 525, name: flute}
objects:
  violin: {body: violin, position_cm: [27, -38, 183], sound: {preset: violin, level_db_spl: 70}}
  flute: {body: flute, position_cm: [-123, -39, 183], sound: {preset: flute, level_db_spl: 70}}
timeline:
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "0"
  - parallel:
    - - move: {object: violin, by_cm: [-40, 0, 0], speed_cm_s: 20}
    - - wait: 0.8
      - play: {object: flute, for_s: 1.5}
  - key: "1"
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "2"
expect:
  min_margin: 0.1        # the comments above give every contest at least twice that
  focus_sequence: [violin, flute, flute]
  focus_changes: 2
  audio_error_deg: 5
  vision_error_cm: 9.5   # half a pixel of disparity at 2.2 m at 320 x 240 (the suite's size)
  map:
    - {key: "0", present: [violin], absent: [flute], with_depth: [violin]}
    - {key: "1", present: [violin, flute]}
