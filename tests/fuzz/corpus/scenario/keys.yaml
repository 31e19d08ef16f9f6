model: scene.xml
objects: {a: {position_cm: [0, 0, 1]}}
? [x]
: 1
timeline: [{wait: 1}]
timeline: [{wait: 2}]
