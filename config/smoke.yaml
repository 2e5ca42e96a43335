# A reduced grid that runs the whole DAG end to end in minutes on 2 cores (CI runs it).
# Overlaid on config.yaml: only the keys named here change.
ars:
  seeds: [0]
  epochs: 25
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
larger_meshes:
  agents:
    - {agent: best_fractal_noise, boxes: [0.6, 0.5, 0.4]}
    - {agent: fixture, boxes: [0.6, 0.5, 0.4]}
trajectory: {steps: 2000}
high_res:
  agent: fixture
  strength: 15
  box: 1.0
mfpt:
  agent: fixture
  strengths: [1, 15]
  boxes: [1.0, 0.8]
montecarlo: {rollouts: 40, cap: 100}
robustness:
  agents: [fixture, sb3]
  box: 1.0
  strengths: [1, 15]
  rollouts: 40
  cap: 100
