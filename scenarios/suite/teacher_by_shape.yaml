# Two quadrilaterals the robot does not know, told apart by the teacher's shapes: a 20 x 10 cm
# tray (2:1) and a 12 x 12 cm tile (1:1), both black plates. Key 0: the tray, seen at the start,
# is an unknown shape: the teacher is asked and answers "tray" by its shape (the tile's 1:1 does
# not fit a 2:1 polygon within 1.6 of side ratio); learned, it is a new object (1.0) and the
# focus. 4 s later the tile slides into view: the graph matcher does not take it for the tray
# (its edge ratios differ by 2, beyond the matcher's 1.35), so it is asked about too and named
# "tile" by its shape: a new object (1.0) against the tray's exp(-4.5 s (1/30 + 1/10)) = 0.55: the
# focus moves to it. Key 1. Two questions, two focus changes, both in the map with depth.
name: teacher_by_shape
model: ../../models/flute_violin.xml
seed: 1
sensors: {image: 640x480, frame_rate_hz: 10, quality: fast, multisamples: 4}
audio: {self_noise_dbfs: -60, motor_noise: true, head: sphere}
teacher:
  - {shape: [[-10, -5], [10, -5], [10, 5], [-10, 5]], name: tray}
  - {shape: [[-6, -6], [6, -6], [6, 6], [-6, 6]], name: tile}
objects:
  # The model's own plates, out of the way behind the robot.
  violin: {body: violin, position_cm: [0, -100, -300]}
  flute: {body: flute, position_cm: [60, -100, -300]}
  tray: {shape: rectangle, size_cm: [20, 10], colour: black, position_cm: [27, -38, 183]}
  tile: {shape: rectangle, size_cm: [12, 12], colour: black, position_cm: [-150, -39, 183]}
timeline:
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "0"
  - wait: 4
  - move: {object: tile, to_cm: [-30, -39, 183], speed_cm_s: 40}
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "1"
expect:
  min_margin: 0.1        # the comments above give every contest at least twice that
  focus_sequence: [tray, tile]
  focus_changes: 2
  teacher_questions: 2
  vision_error_cm: 9.5
  map:
    - {key: "0", present: [tray], absent: [tile], with_depth: [tray]}
    - {key: "1", present: [tray, tile], with_depth: [tray, tile]}
