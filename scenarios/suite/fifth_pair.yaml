# Two pitches a fifth (330 and 495 Hz: every second harmonic of the violin is every third of the flute's), taught when first heard.
# Key 0: the violin is new (strong). Its sound: an onset of a known object (the teacher names
# the new pitch "violin"), max(value, 0.6): the focus stays, key 1. The flute sounds out of view:
# a new object by its pitch (1.0, above the violin's value): the robot turns to it, key 2. Two
# focus changes.
name: fifth_pair
model: ../../models/flute_violin.xml
seed: 1
sensors: {image: 640x480, frame_rate_hz: 10, quality: fast, multisamples: 4}
audio: {self_noise_dbfs: -60, motor_noise: true, head: sphere}
knowledge: ../flute_violin.knowledge.yaml
teacher:
  - {sound_hz: 330, name: violin}
  - {sound_hz: 495, name: flute}
objects:
  violin:
    body: violin
    position_cm: [27, -38, 183]
    sound: {f0_hz: 330, harmonics: [1, 0.6, 0.4, 0.3, 0.2], level_db_spl: 70}
  flute:
    body: flute
    position_cm: [-123, -39, 183]
    sound: {f0_hz: 495, harmonics: [1, 0.6, 0.4, 0.3, 0.2], level_db_spl: 70}
timeline:
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "0"
  - play: violin
  - wait: 1.5
  - key: "1"
  - stop: violin
  - wait: 0.5
  - play: flute
  - wait: 1.5
  - stop: flute
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "2"
expect:
  focus_sequence: [violin, violin, flute]
  focus_changes: 2
  audio_error_deg: 5
  vision_error_cm: 5
