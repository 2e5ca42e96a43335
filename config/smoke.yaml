# A reduced grid that runs the whole DAG end to end in minutes on 2 cores (CI runs it).
# Overlaid on config.yaml: only the keys named here change.
threads: 1             # small batches gain little from a second thread: two jobs at a time instead
ars:
  seeds: [0]
  epochs: 18
  fractal_epochs: 2
sb3:
  seeds: [0]
  timesteps: {ppo: 1024, sac: 600}
  hyperparams:
    ppo: {n_steps: 512, batch_size: 64, n_epochs: 1}
    sac: {learning_starts: 100, batch_size: 64}
external_agents:
  fixture: tests/data/hopper_ars_seed0.npz
seed_states: {n_initial: 4, drop: 3, keep: 2, seed: 0}
mesh:
  max_states: 100      # marginal smoke-trained gaits can have thousands of states: flagged incomplete
table_mesh_sizes:
  boxes: [0.5, 0.4]
best:
  box: 0.4
profiles:
  random25: {kind: random_xz, n: 25, low: 5.0, high: 15.0, seed: 0}
larger_meshes:
  profile: random25    # a quarter of the paper's 100 pushes: the same rules at a quarter of the cost
  agents:
    - {agent: best_fractal_noise, boxes: [0.6, 0.5, 0.4]}
    - {agent: fixture, boxes: [0.6, 0.5, 0.4]}
trajectory: {steps: 2000}
high_res:
  agent: fixture
  strength: 15
  box: 1.0
mfpt:                  # the paper's 100 pushes: the fixture falls under x15 (its 25-push set is benign up to x20)
  agent: fixture
  strengths: [1, 15]
  boxes: [1.0]         # one box: the convergence verdicts have their own tests (tests/test_verdict.py, test_tables.py)
estimators:
  sampled: {samples_per_box: 4, pushes_per_sample: 10, push_seed: 0}
montecarlo: {rollouts: 20, cap: 60, pushset_draws: 1}
robustness:
  estimators: [paper, sampled]
  agents: [fixture]   # an SB3 agent goes through the sweep in the analyse-policy test (rl-zoo's PPO)
  box: 1.0
  strengths: [1, 15, 30]   # x30: the fixture falls within the cap, so its MFPT error is split (with another push-set draw)
  rollouts: 20
  max_rollouts: 60   # a second stage where the first 20 fell early (at most 20 x 60 apexes in all)
  cap: 60
