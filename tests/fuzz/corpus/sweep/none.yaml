scenarios: s.yaml
