# The flute/violin story to key 3 with the plates turned: the violin's square 20 degrees about the
# vertical (its width foreshortened to cos 20 = 0.94), the flute's triangle turned to face the
# robot's head from where it stands (34 degrees left). The rules give the story's foci: the
# violin new at the start, playing, moving while attended; the flute's onset new (1.0) against
# the violin's faded value, then seen and fused. Recognition of plates turned this little is the
# matcher's (its tolerances: 20 degrees of angle, 1.35 of edge ratio, docs/vision.md).
name: turned_plates
model: ../../models/flute_violin.xml
seed: 1
sensors: {image: 640x480, frame_rate_hz: 10, quality: fast, multisamples: 4}
audio: {self_noise_dbfs: -60, motor_noise: true, head: sphere}
knowledge: ../flute_violin.knowledge.yaml
objects:
  violin: {body: violin, position_cm: [27, -38, 183], yaw_deg: 20,
           sound: {preset: violin, level_db_spl: 70}}
  flute: {body: flute, position_cm: [-123, -39, 183], face: robot,
          sound: {preset: flute, level_db_spl: 70}}
timeline:
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "0"
  - play: violin
  - wait: 1.5
  - key: "1"
  - stop: violin
  - wait: 0.5
  - move: {object: violin, by_cm: [-50, 0, 0], speed_cm_s: 20}
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "2"
  - play: flute
  - wait: 1.5
  - stop: flute
  - wait_settled: {timeout_s: 10, still_s: 0.5}
  - key: "3"
expect:
  min_margin: 0.1        # the comments above give every contest at least twice that
  focus_sequence: [violin, violin, violin, flute]
  focus_changes: 2
  audio_error_deg: 5
  vision_error_cm: 9.5
  map:
    - {key: "3", present: [violin, flute], with_depth: [flute]}
