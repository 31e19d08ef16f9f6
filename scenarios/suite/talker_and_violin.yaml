# Real sounds: a violin from the General MIDI SoundFont (FluidSynth) and a talking person
# (eSpeak NG), the same plates as the flute/violin scene (docs/acoustics.md, "Sources").
# Key 0: the violin's square is visible on the right: new (strong, 1.0); the robot turns to it.
# Key 1: the violin plays three bowed notes, C4 (262 Hz, the knowledge's violin pitch) with a
# 20-cent vibrato, 0.1 s apart (the releases may join them): its sounds are onsets of the known
# violin (max(value, 0.6)): the focus stays.
# Key 2: the person (the triangle, out of view 34 degrees left) says a sentence with a female
# voice (eSpeak's en+f3, about 200 Hz): its voiced parts are sounds at the knowledge's voice
# (200 Hz within 25 %), a new object by its sound (1.0, above the violin's 0.6 at most): the
# robot turns to it, sees the triangle and keeps it. Its consonants come from the same place:
# the talker's sounds too. Two focus changes: none -> violin -> talker.
name: talker_and_violin
model: ../../models/flute_violin.xml
seed: 1
sensors: {image: 640x480, frame_rate_hz: 10, quality: fast, multisamples: 4}
audio: {self_noise_dbfs: -60, motor_noise: true, head: sphere}
knowledge: talker.knowledge.yaml
objects:
  violin:
    body: violin
    position_cm: [27, -38, 183]
    sound:
      instrument:
        program: violin
        notes:
          - {key: C4, start_s: 0.0, duration_s: 0.6}
          - {key: C4, start_s: 0.7, duration_s: 0.6}
          - {key: C4, start_s: 1.4, duration_s: 0.8}
        vibrato_cents: 20
      level_db_spl: 72
  talker:
    body: flute
    position_cm: [-123, -39, 183]
    sound:
      speech: {text: "Hello robot. Please look at me while I talk to you.", voice: en+f3}
      level_db_spl: 68
timeline:
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "0"
  - play: violin
  - wait: 2.3
  - stop: violin
  - key: "1"
  - wait: 0.5
  - play: talker
  - wait: 3.0
  - stop: talker
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "2"
expect:
  focus_sequence: [violin, violin, talker]
  focus_changes: 2
