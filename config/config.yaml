# The paper's grid (Gillen & Byl). Every key is documented in config/README.md.
threads: 2
env: Hopper-v5          # the robot: Hopper-v5 or Walker2d-v5 (its results go to results/<env>/)

ars:
  regimes: [standard, standard_noise, fractal, fractal_noise]
  seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  epochs: 750            # standard / standard_noise epochs from zero weights (the original code's count)
  fractal_epochs: 250    # fractal / fractal_noise: this many more, from the same seed's standard agent
  hyper:
    alpha: 0.02
    nu: 0.025
    n_directions: 50
    top_b: 20
    step_divisor: b
    bias: false
    alive_shift: 1.0
    restart_stats: false
    eval_episodes: 3
    fractal_transient: 200
    mesh_init_box: 0.01
    mesh_factor: 1.5
  noise: {action: 0.01, obs: 0.001}

sb3:
  algos: [ppo, sac]
  seeds: [0]
  timesteps: {ppo: 1000000, sac: 1000000}
  eval_every: 25000  # rl-zoo's eval_freq: evaluated every so many steps, the best evaluation's model is kept
  hyperparams: {ppo: {}, sac: {}}

external_agents: {}

apex:
  push_duration: 0.01
  min_steps: 10
  max_steps: 250
  failure: height
  require_flight: false

seed_states: {n_initial: 10, drop: 5, keep: 3, seed: 0}

profiles:
  linear25: {kind: linear, n: 25, low: -15.0, high: 15.0, axis: x}
  random100: {kind: random_xz, n: 100, low: 5.0, high: 15.0, seed: 0}

mesh:
  batch_states: 64
  max_states: 3000000
  max_seconds: null
  checkpoint_seconds: 300

table_mesh_sizes:
  profile: linear25
  strength: 1
  boxes: [0.4, 0.3, 0.2, 0.1]

best:
  box: 0.1

larger_meshes:
  profile: random100
  strength: 1
  agents:
    - agent: best_standard_noise
      boxes: [0.02, 0.02392, 0.02861, 0.03422, 0.04093, 0.04896, 0.05856, 0.07004, 0.08377, 0.1]
    - agent: best_fractal_noise
      boxes: [0.01, 0.01292, 0.01668, 0.02154, 0.02783, 0.03594, 0.04642, 0.05995, 0.07743, 0.1]

trajectory: {steps: 10000, transient: 200, seed: 0}

high_res:
  agent: best_fractal_noise
  profile: random100
  strength: 1
  box: 0.005

mfpt:
  agent: best_fractal_noise
  profile: random100
  strengths: [1, 15]     # the paper's newtons, and x15 where a 3250-return ARS agent falls after ~100 hops
  boxes: [0.02154, 0.02783, 0.03594, 0.04642, 0.05995, 0.07743, 0.1]
  estimators: [paper, sampled]   # the default, if left out: [paper]

estimators:            # mesh estimators beside `paper` (Algorithm 1): sampled cell maps (fracmesh.cellmap)
  sampled: {samples_per_box: 10, pushes_per_sample: 10, push_seed: 0}

posterior: {draws: 200}   # Dirichlet draws of each chain for the MFPT's 95 % interval

chain: {start: seed_states}   # where each mesh's chain starts: its seed boxes weighted by their seed states

convergence: {estimators: [paper, sampled], cases: []}   # `make convergence` (config/convergence.yaml)

montecarlo: {rollouts: 2500, cap: 2000, seed: 0, pushset_draws: 3}   # pushset_draws: other draws of a random push set (the decomposition)

robustness:
  agents: [best_standard, best_standard_noise, best_fractal, best_fractal_noise, sb3]
  profile: random100
  box: 0.2
  estimators: [paper, sampled]   # each strength's box also meshed by the sampled cell map, beside Algorithm 1
  strengths: [1, 5, 10, 15, 20, 30, 40]
  rollouts: 200
  cap: 1000
