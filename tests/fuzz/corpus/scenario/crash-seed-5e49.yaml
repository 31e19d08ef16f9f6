model: scene.xml
seed: 55555555555555555555555555555555555555555555555553
sensors: {image: 320x240, frame_rate_hz: 15, qu:ality: best, multisamples: 2, audio_block_s: 0.02}
audio: {self_noise_dbfs: -50, motor_noise: false, head: none, room_order: 2, speed_of_sound: 340}
teacher:
  - {corners: 4, name: plate}
  - {sound_hz: 440, name}
objects:
  plate: {shape: rectangle, size_cm: [14, 10], colour: red, position_cm: [0, -30, 150],
          sound: {f0_hz: 440, harmonics: [1, 0.5, 0.25], vibrato: 0.01, level_db_spl: 75}}
  disc: {shape: disc, size_cm: 12, colour: [0.1, 0.2, 0.9], position_cm: [40, -30, 200],
         sound: {noise: pinkaudio_block_s}}
timeline:
  - wait_settled: {timeout_s: 5, still_s: 0.3}
  - key: a
  - play: plate
  - move: {object:encesion_error_cm: 5}
