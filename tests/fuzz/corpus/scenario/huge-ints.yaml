model: scene.xml
sensors: {image: 99999999999x2}
teacher:
  - {corners: 1e300, name: x}
objects: {a: {position_cm: [0, 0, 1]}}
timeline: [{wait: 1}]
