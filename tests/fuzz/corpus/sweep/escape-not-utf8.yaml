scenarios: s.yaml
name: "bad \xff \ud800"
parameters:
  - {set: a.b, values: ["\udfff"]}
