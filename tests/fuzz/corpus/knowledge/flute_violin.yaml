# What the robot knows before the flute/violin scenario (docs/knowledge-format.md): the violin's
# square plate with its 262 Hz pitch, the flute's triangle with its 525 Hz pitch.
sounds:
  - name: violin_pitch
    f0_hz: 262
    tolerance: 0.03
  - name: flute_pitch
    f0_hz: 525
    tolerance: 0.03
shapes:
  - name: square
    vertices: [[0, 0], [14, 0], [14, 14], [0, 14]]
    edges: [[0, 1], [1, 2], [2, 3], [3, 0]]
  - name: triangle
    vertices: [[0, 0], [10, 0], [5, 8.66]]
    edges: [[0, 1], [1, 2], [2, 0]]
objects:
  - name: violin
    shape: square
    sound: violin_pitch
  - name: flute
    shape: triangle
    sound: flute_pitch
