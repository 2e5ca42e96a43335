"""fracmesh: mesh-based reachability analysis of RL locomotion policies.

Reproduces Gillen & Byl, *Mesh Based Analysis of Low Fractal Dimension RL
Policies*, on gymnasium's Hopper-v5 (and Walker2d-v5). Layers (each imports only from above):
physics (`robots`: one description per walker, `simulator`), `policies`, `rollouts`, generic science
(`dimension`, `mesh`, `markov`, `disturbances`), experiments (`ars`,
`baselines`, `montecarlo`, `sweep`, `tables`, `figures`), edges (`cli`, `io`).
"""

__version__ = "0.1.0"
