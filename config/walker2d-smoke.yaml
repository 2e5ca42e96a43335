# The smoke grid on Walker2d-v5 (CI runs it): the whole DAG end to end in a few minutes on 2 cores.
# Overlaid on config.yaml, not on smoke.yaml (that one adds a Hopper fixture agent). Results go to
# results/Walker2d-v5/, beside the Hopper's.
env: Walker2d-v5
threads: 1             # two jobs at a time (as config/smoke.yaml)
ars:
  regimes: [standard, fractal]
  seeds: [0]
  epochs: 15
  fractal_epochs: 2
sb3:
  algos: [ppo]
  seeds: [0]
  timesteps: {ppo: 1024}
  hyperparams:
    ppo: {n_steps: 512, batch_size: 64, n_epochs: 1}
external_agents:
  fixture: tests/data/walker2d_ars_seed0.npz   # a committed Walker2d ARS agent that walks (config/walker2d.yaml)
seed_states: {n_initial: 4, drop: 3, keep: 2, seed: 0}
mesh:
  max_states: 100
table_mesh_sizes:
  boxes: [0.5, 0.4]
best:
  box: 0.4
profiles:
  random25: {kind: random_xz, n: 25, low: 5.0, high: 15.0, seed: 0}
larger_meshes:
  profile: random25
  agents:
    - {agent: best_fractal, boxes: [0.6, 0.5]}
    - {agent: fixture, boxes: [0.6, 0.5]}
trajectory: {steps: 2000}
high_res:
  agent: fixture
  profile: random25
  strength: 15
  box: 1.0
mfpt:
  agent: fixture
  profile: random25
  strengths: [1, 15]
  boxes: [1.0]
  estimators: [paper]   # the sampled cell map runs in the Hopper's smoke grid; here the robot is what is new
montecarlo: {rollouts: 20, cap: 100}
robustness:
  agents: [fixture, best_standard]   # the SB3 baseline is in the baselines table; its torch policy steps slowly
  estimators: [paper]   # as the MFPT validation's: the Hopper's smoke grid runs the sampled sweep
  profile: random25
  box: 1.0
  strengths: [1, 15]
  rollouts: 20
  cap: 100
