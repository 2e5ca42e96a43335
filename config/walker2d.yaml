# The paper's analysis on Walker2d-v5 (issue 12): ARS standard and fractal, one seed, the same protocol
# as config/reference.yaml at Walker2d's scale. Overlaid on config.yaml; results in results/Walker2d-v5/.
# Push profiles stay in newtons: the Walker2d (torso 3.5 kg of ~14 kg) is pushed by the Hopper's forces.
env: Walker2d-v5
ars:
  regimes: [standard, fractal]
  seeds: [0]
  epochs: 200            # from zero weights
  fractal_epochs: 100    # more, from the standard agent, with the return divided by D_m (n = 17 dims)
sb3:
  algos: []
  seeds: [0]
table_mesh_sizes: {profile: linear25, strength: 1, boxes: [0.4, 0.3, 0.2, 0.1]}
best: {box: 0.1}
larger_meshes:
  profile: random100
  strength: 1
  agents:
    - {agent: best_standard, boxes: [0.4, 0.3, 0.2, 0.15]}
    - {agent: best_fractal, boxes: [0.4, 0.3, 0.2, 0.15]}
high_res: {agent: best_fractal, profile: random100, strength: 1, box: 0.15}
mfpt:
  agent: best_fractal
  profile: random100
  strengths: [1, 20]
  caps: [100, 300]
  boxes: [0.8, 0.6, 0.5, 0.4, 0.3]
montecarlo: {rollouts: 1000, cap: 300, seed: 0}
mesh: {max_states: 2500}
profiles:
  random25: {kind: random_xz, n: 25, low: 5.0, high: 15.0, seed: 0}
robustness:
  agents: [best_standard, best_fractal]
  profile: random25
  box: 1.0
  strengths: [1, 5, 10, 20, 40, 80]
  rollouts: 100
  cap: 100
results_page:
  title: "fracmesh on Walker2d-v5: the paper's analysis on a walker"
