model: scene.xml
seed: 3
audio:
  room:
    world_min_m: [-4, -3.5, 0]
    world_max_m: [3.5, 3.5, 3]
    max_order: 4
    absorption: {walls: [0.02, 0.02, 0.03, 0.04, 0.05, 0.05, 0.05], floor: 0.3, ceiling: 0.6}
    air: {temperature_c: 20, humidity_percent: 50, pressure_kpa: 101.325}
    late_tail: true
objects:
  violin: {body: violin, position_cm: [27, -38, 183], yaw_deg: 30, sound: {instrument: {program: 40, vibrato_cents: 20, notes: [{key: G3, start_s: 0, duration_s: 1, velocity: 90}]}}}
  talker: {body: flute, position_cm: [-50, -38, 183], face: robot, sound: {speech: {text: "hello robot", voice: en, pitch: 50, range: 50, words_per_minute: 160}}}
  fan: {body: flute, position_cm: [0, 0, 300], sound: {noise: pink, level_db_spl: 60}}
robot: {joints_deg: {neck_pan: 40}, zoom: 2}
timeline:
  - parallel:
      - [{move: {object: violin, path: [{to_cm: [40, -38, 183], speed_cm_s: 20}, {to_cm: [0, -38, 200]}], wait: false}}]
      - [{play: {object: talker, after_s: 0.5, for_s: 2}}]
  - wait_until: {focus: talker, timeout_s: 5}
  - turn: {object: violin, by_deg: 45}
  - key: "1"
expect:
  focus: {"1": talker}
  min_margin: 0.1
  teacher_questions: 0
