# Six short jobs (the flute/violin scenario up to its second key at 320 x 240) for the SLURM
# integration test: the same plan through the SLURM and the local executor.
name: slurm_six
scenarios: [../../../scenarios/flute_violin.yaml]
seeds: [1, 2, 3]
flags: {size: 320x240, until_key: "1"}
parameters:
  - {set: objects.violin.position_cm.0, values: [27, 15]}
