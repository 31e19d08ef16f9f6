# The robot starts turned away (a start pose): its body 80 degrees to the left, so the violin at
# 8 degrees right of the report frame's axis is 88 degrees off the cameras' axes, out of view
# (the field of view is 45 degrees wide), and the flute (34 degrees left) 46 degrees off: neither
# is seen.
# Nothing is seen at the start: no focus. The violin plays at 0.5 s: its onset makes a new object
# (1.0) against the weak centre (0.2): the focus is the violin and the robot turns to its sound,
# then sees it (fused with the sound: with depth). Key 0 when it has settled. 1.5 s later the
# flute plays: a new object (1.0) against the violin, attended for about 4 s since its onset,
# exp(-4 s (1/30 + 1/10)) = 0.59: the flute takes the focus. Key 1. Two focus changes; the
# knowledge covers both sounds, so the teacher is never asked.
name: start_turned_away
model: ../../models/flute_violin.xml
seed: 1
sensors: {image: 640x480, frame_rate_hz: 10, quality: fast, multisamples: 4}
audio: {self_noise_dbfs: -60, motor_noise: true, head: sphere}
knowledge: ../flute_violin.knowledge.yaml
robot:
  joints_deg: {body_yaw: 80}
objects:
  violin: {body: violin, position_cm: [27, -38, 183], sound: {preset: violin, level_db_spl: 70}}
  flute: {body: flute, position_cm: [-123, -39, 183], sound: {preset: flute, level_db_spl: 70}}
timeline:
  - wait: 0.5
  - play: {object: violin, for_s: 1.5}
  - wait_until: {focus: violin, timeout_s: 3}
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "0"
  - wait: 1.5
  - play: {object: flute, for_s: 1.5}
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "1"
expect:
  min_margin: 0.1        # the comments above give every contest at least twice that
  focus_sequence: [violin, flute]
  focus_changes: 2
  audio_error_deg: 5
  teacher_questions: 0
  map:
    - {key: "0", present: [violin], absent: [flute], with_depth: [violin]}
