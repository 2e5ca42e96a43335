# `fracmesh analyse-policy PATH`: a lighter analysis of one agent (minutes, not hours, on 2 cores).
# Overlaid on config.yaml; analyse-policy adds the agent itself on top (results/agents/<name>/config.yaml).
table_mesh_sizes: {boxes: [0.4, 0.3, 0.2]}
best: {box: 0.2}
mfpt:
  strengths: [1, 15]
  boxes: [0.4, 0.3, 0.2]
montecarlo: {rollouts: 500, cap: 500}
robustness:
  box: 0.4
  strengths: [1, 5, 15, 40]
  rollouts: 100
  cap: 300
