# `make convergence` (issue 19): compute the convergence cases of config/reference.yaml (the MFPT
# against box size, push count and estimator) here, instead of reading the committed analyses.
# Overlaid on config/reference.yaml. About an hour on 2 cores: run it in the background; each mesh
# is checkpointed and resumes. `make reference-publish` then commits its analyses to reference/.
convergence:
  analyses: results
