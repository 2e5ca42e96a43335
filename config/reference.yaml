# The reference grid (issue 9): the paper's four regimes x seeds 0-4, trained once, published
# under reference/, and analysed by `make reference` from the committed agents.
# Overlaid on config.yaml: only the keys named here change.
ars:
  # the paper's four regimes and the equal-training control (issue 20), its seeds as they are committed
  regimes: [standard, standard_noise, fractal, fractal_noise, standard_long]
  regime_seeds: {standard_long: [0, 1, 2, 3, 4]}
  seeds: [0, 1, 2, 3, 4]
  epochs: 200            # standard / standard_noise from zero weights
  fractal_epochs: 250    # fractal / fractal_noise: the paper's 250 more, from the same seed's standard agent
sb3:
  algos: [ppo, sac]
  seeds: [0]
  timesteps: {ppo: 1000000, sac: 200000}
trained_agents: reference/agents   # the committed agents: `make reference` plans no training job
external_agents:       # rl-zoo's published Hopper-v3 agents, read from shared/ beside the checkout
  zoo_ppo: ../shared/agents/rl-zoo/ppo/Hopper-v3_1/Hopper-v3.zip
  zoo_sac: ../shared/agents/rl-zoo/sac/Hopper-v3_1/Hopper-v3.zip
# Analysis: the paper's protocol, with caps chosen so `make reference` fits 90 min on 2 cores.
table_mesh_sizes: {profile: linear25, strength: 1, boxes: [0.4, 0.3, 0.2, 0.1], pooled_scale: true}  # and in one scale
best: {box: 0.1}
larger_meshes:         # Table II: 100 random pushes, the same five boxes 2^(-1/3) apart for both agents, as small
  profile: random100   # as fits the budget (the best standard noise agent's mesh has ~100 states at 0.1)
  strength: 1
  agents:
    - {agent: best_standard_noise, boxes: [0.126, 0.1, 0.0794, 0.063, 0.05]}
    - {agent: best_fractal_noise, boxes: [0.126, 0.1, 0.0794, 0.063, 0.05]}
  per_seed:            # Table II on every seed: Table I's pushes at nine boxes over 4x (0.4-0.1: 100 pushes do not fit)
    regimes: [standard_noise, fractal_noise]
    profile: linear25
    boxes: [0.4, 0.336, 0.3, 0.238, 0.2, 0.168, 0.141, 0.119, 0.1]
high_res: {agent: best_fractal_noise, profile: random100, strength: 1, box: 0.05}
pca: {agent: best_fractal_noise, profile: random100, strength: 30, box: 0.7}   # the x30 MFPT mesh: it has failures
mfpt:                  # the paper's strength, and x30, where the best fractal noise agent falls after ~50 hops
  agent: best_fractal_noise   # (at x20 none of 1000 rollouts fell within 500 apexes; at x40 ~13)
  profile: random100
  strengths: [1, 30]
  caps: [100, 500]     # at x1 nothing falls: every rollout runs to the cap
  boxes: [0.9, 0.7]   # x30: 214 and 582 states; the sampled cell map goes finer as a convergence case
  estimators: [paper, sampled]       # Algorithm 1 beside the sampled cell map (10 arrivals x 10 fresh pushes a box)
  mesh_draws: 3        # the box-0.9 paper meshes also on 3 other draws of the 100 pushes (seeds 1-3, as the push-set Monte Carlo's)
montecarlo: {rollouts: 1000, cap: 500, seed: 0, pushset_draws: 3}
chain: {start: seed_boxes}   # the published analyses' start (each seed box once); the next full run drops this line
mesh: {max_states: 2500}  # a robust agent under strong pushes spreads over thousands of boxes: flagged incomplete
profiles:              # the robustness sweep's meshes: 25 of the same random pushes (its Monte Carlo draws afresh)
  random25: {kind: random_xz, n: 25, low: 5.0, high: 15.0, seed: 0}
estimators:            # mesh estimators beside `paper` (fracmesh.cellmap), at the same cost per box (100 transitions)
  sampled: {samples_per_box: 10, pushes_per_sample: 10, push_seed: 0}
convergence:           # MFPT against box size, push count and estimator (issue 19): computed by `make convergence`
  analyses: reference  # (config/convergence.yaml: analyses from results), redrawn here from the committed analyses
  estimators: [paper, sampled]
  cases:               # the paper estimator also with the further profiles' push sets at the coarsest box
    # standard_noise_s2, standard_s3 and fractal_noise_s3 are the best agents of their regimes (results/select)
    - {agent: best_fractal_noise, strength: 30, profiles: [random100, random25], boxes: [0.9, 0.7], estimators: [paper], rollouts: 1000, cap: 500}
    - {agent: fractal_noise_s3, strength: 30, profiles: [random100], boxes: [0.9, 0.7, 0.5], estimators: [sampled], rollouts: 1000, cap: 500}
    - {agent: standard_noise_s2, strength: 10, profiles: [random25], boxes: [1.0, 0.7, 0.5], rollouts: 1000, cap: 1000}
    - {agent: standard_s3, strength: 20, profiles: [random100], boxes: [1.0, 0.7], rollouts: 1000, cap: 2000}
    - {agent: best_standard, strength: 10, profiles: [random25], boxes: [1.0, 0.7], rollouts: 100, cap: 100}   # false-safe at 1.0
    - {agent: ppo_s0, strength: 1, profiles: [random25], boxes: [1.0], estimators: [paper], rollouts: 100, cap: 100}  # false-safe
    - {agent: zoo_ppo, strength: 5, profiles: [random25], boxes: [1.0], estimators: [paper], rollouts: 100, cap: 100}  # false-safe
    - {agent: best_fractal_noise, strength: 20, profiles: [random100], boxes: [0.9, 0.7], estimators: [sampled], rollouts: 100, cap: 500}  # beyond Monte Carlo's reach
    - {agent: fractal_noise_s3, strength: 25, profiles: [random100], boxes: [0.9, 0.7], estimators: [sampled], rollouts: 100, cap: 500}
robustness:
  # The SB3 agents (but rl-zoo's SAC, which falls within two hops) are left out: their policies step at
  # ~2.5k policy steps/s here (torch per step), so their 5 strengths x (mesh, Monte Carlo, push-set Monte
  # Carlo) cost over an hour; rl-zoo's PPO at x5 and x10 and our PPO at x1 are convergence cases instead.
  agents: [best_standard, best_standard_noise, best_fractal, best_fractal_noise, zoo_sac]
  profile: random25
  box: 1.0
  strengths: [1, 5, 10, 20, 30]
  estimators: [paper, sampled]   # the sampled cell map beside Algorithm 1 at the same box (100 transitions a box)
  mesh_draws: 3        # each mesh also on 3 other draws of its 25 pushes: is a never-failing mesh so on its own draw only?
  rollouts: 100
  max_rollouts: 1000   # a second stage where the first 100 fell early: up to 1000 rollouts, at most 100 x 100 apexes
  cap: 100
results_page:
  title: "fracmesh reference results: Gillen & Byl on Hopper-v5"
  intro: report/reference_intro.md
