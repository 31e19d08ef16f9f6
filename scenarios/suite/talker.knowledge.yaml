# What the robot knows before the talker scenario (docs/knowledge-format.md): the violin's square
# with its 262 Hz pitch, and a person's triangle with a voice: a pitch of 200 Hz within 25 %
# (a female voice glides over 150 to 250 Hz as it speaks, where an instrument holds its note).
sounds:
  - name: violin_pitch
    f0_hz: 262
    tolerance: 0.03
  - name: voice
    f0_hz: 200
    tolerance: 0.25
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
  - name: talker
    shape: triangle
    sound: voice
