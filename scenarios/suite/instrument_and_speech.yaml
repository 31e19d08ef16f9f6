# Sounds of every kind are scored (docs/scenario-format.md, "The truth of every sound"): a piano
# (three notes apart, through FluidSynth) to the right and a talker (eSpeak NG) to the left,
# heard while the robot looks about. Each note and each phrase is an onset with its rendered
# truth; every onset heard is scored against it. No foci are expected (the robot learns neither:
# the teacher declines); the bounds are the paper's range for real sounds (3.4 to 8.8 degrees,
# docs/architecture.md), per object.
name: instrument_and_speech
model: ../../models/flute_violin.xml
seed: 1
sensors: {image: 640x480, frame_rate_hz: 10, quality: fast, multisamples: 4}
audio: {self_noise_dbfs: -60, motor_noise: true, head: sphere}
objects:
  piano:
    body: violin
    position_cm: [27, -38, 183]
    sound:
      instrument:
        program: piano
        notes:
          - {key: C4, start_s: 0.0, duration_s: 0.5}
          - {key: E4, start_s: 1.5, duration_s: 0.5}
          - {key: G4, start_s: 3.0, duration_s: 0.5}
        loop: false
      level_db_spl: 72
  talker:
    body: flute
    position_cm: [-123, -39, 183]
    sound: {speech: {text: "Hello robot.", loop: false}, level_db_spl: 70}
timeline:
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - play: piano
  - wait: 4.5
  - stop: piano
  - play: talker
  - wait: 3
expect:
  objects:
    piano: {audio_error_deg: 9}
    talker: {audio_error_deg: 9}
