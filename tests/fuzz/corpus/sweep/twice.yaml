scenarios: s.yaml
parameters:
  - {set: a.b, values: [1], name: a}
  - {set: a.b, values: [2], name: b}
