# The reference grid (issue 9): the paper's four regimes x seeds 0-4, trained once, published
# under reference/, and analysed by `make reference` from the committed agents.
# Overlaid on config.yaml: only the keys named here change.
ars:
  seeds: [0]             # the seeds published so far (reference/agents); the plan is 0-4
  epochs: 200            # standard / standard_noise from zero weights
  fractal_epochs: 250    # fractal / fractal_noise: the paper's 250 more, from the same seed's standard agent
sb3:
  algos: []              # published so far; the plan: [ppo, sac]
  seeds: [0]
  timesteps: {ppo: 1000000, sac: 100000}
trained_agents: reference/agents   # the committed agents: `make reference` plans no training job
