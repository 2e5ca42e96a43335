$schema: "https://json-schema.org/draft/2020-12/schema"
description: fracmesh workflow configuration (see config/README.md)
type: object
additionalProperties: false
definitions:
  regime: {enum: [standard, standard_noise, fractal, fractal_noise, standard_long, standard_noise_long]}  # fracmesh.ars.REGIMES
  box: {type: number, exclusiveMinimum: 0, maximum: 10}
  strength: {type: number, exclusiveMinimum: 0}
  boxes: {type: array, items: {$ref: "#/definitions/box"}, minItems: 1, uniqueItems: true}
  agent: {type: string, pattern: "^[A-Za-z][A-Za-z0-9-]*(_[A-Za-z0-9-]+)*$"}
  profile_name: {type: string, pattern: "^[A-Za-z][A-Za-z0-9-]*$"}
  estimator_name: {type: string, pattern: "^[A-Za-z][A-Za-z0-9]*$"}  # `paper` is Algorithm 1, the others config `estimators`
  estimator_list: {type: array, items: {$ref: "#/definitions/estimator_name"}, minItems: 1, uniqueItems: true, default: [paper]}
properties:
  threads: {type: integer, minimum: 1, default: 2}
  env: {enum: [Hopper-v5, Walker2d-v5], default: Hopper-v5}  # the robot (fracmesh.robots); first = default
  trained_agents: {type: string, minLength: 1}  # default: the workflow's own results/train (of this env)
  ars:
    type: object
    additionalProperties: false
    required: [regimes, seeds, epochs, fractal_epochs]
    properties:
      regimes:
        type: array
        minItems: 1
        uniqueItems: true
        items: {$ref: "#/definitions/regime"}
      seeds: {type: array, items: {type: integer, minimum: 0}, minItems: 1, uniqueItems: true}
      epochs: {type: integer, minimum: 1}
      regime_seeds:
        type: object
        description: "a regime's seeds where fewer than ars.seeds (its agents still being trained)"
        additionalProperties: {type: array, items: {type: integer, minimum: 0}, minItems: 1, uniqueItems: true}
      fractal_epochs: {type: integer, minimum: 1, description: "further epochs of the fine-tuned regimes (fractal, fractal_noise and the *_long controls)"}
      hyper:
        type: object
        additionalProperties: false
        default: {}
        properties:
          alpha: {type: number, exclusiveMinimum: 0, default: 0.02}
          nu: {type: number, exclusiveMinimum: 0, default: 0.025}
          n_directions: {type: integer, minimum: 1, default: 50}
          top_b: {type: integer, minimum: 1, default: 20}
          step_divisor: {enum: [b, N], default: b}
          bias: {type: boolean, default: false}
          alive_shift: {type: number, minimum: 0, default: 1.0}
          restart_stats: {type: boolean, default: false}
          eval_episodes: {type: integer, minimum: 0, default: 3}
          fractal_transient: {type: integer, minimum: 0, default: 200}
          mesh_init_box: {type: number, exclusiveMinimum: 0, default: 0.01}
          mesh_factor: {type: number, exclusiveMinimum: 1, default: 1.5}
      noise:
        type: object
        additionalProperties: false
        default: {}
        properties:
          action: {type: number, minimum: 0, default: 0.01}
          obs: {type: number, minimum: 0, default: 0.001}
  sb3:
    type: object
    additionalProperties: false
    properties:
      algos: {type: array, items: {enum: [ppo, sac]}, uniqueItems: true, default: [ppo, sac]}
      seeds: {type: array, items: {type: integer, minimum: 0}, uniqueItems: true, default: [0]}
      timesteps:
        type: object
        additionalProperties: false
        properties:
          ppo: {type: integer, minimum: 1}
          sac: {type: integer, minimum: 1}
      eval_every: {type: integer, minimum: 1, default: 25000}
      hyperparams:
        type: object
        additionalProperties: false
        properties:
          ppo: {type: object}
          sac: {type: object}
  external_agents:
    type: object
    default: {}
    propertyNames: {$ref: "#/definitions/agent"}
    additionalProperties:
      oneOf:
        - {type: string, pattern: "\\.(npz|zip)$"}
        - type: object
          additionalProperties: false
          required: [model]
          properties:
            model: {type: string, pattern: "\\.zip$"}
            normalization: {type: string, pattern: "(\\.(npz|pkl)|^none)$"}  # none: trained on raw observations
  apex:
    type: object
    additionalProperties: false
    properties:
      push_duration: {type: number, minimum: 0, default: 0.01}
      min_steps: {type: integer, minimum: 1, default: 10}
      max_steps: {type: integer, minimum: 2, default: 250}
      failure: {enum: [height, unhealthy, one_peak], default: height}
      min_dip: {type: number, minimum: 0}   # one_peak's tolerance (m); no default, so that unset it leaves every rule's params as they were
      require_flight: {type: boolean, default: false}
  seed_states:
    type: object
    additionalProperties: false
    properties:
      n_initial: {type: integer, minimum: 1, default: 10}
      drop: {type: integer, minimum: 0, default: 5}
      keep: {type: integer, minimum: 1, default: 3}
      seed: {type: integer, minimum: 0, default: 0}
  profiles:
    type: object
    minProperties: 1
    propertyNames: {$ref: "#/definitions/profile_name"}
    additionalProperties:
      oneOf:
        - type: object
          additionalProperties: false
          required: [kind, n, low, high]
          properties:
            kind: {const: linear}
            n: {type: integer, minimum: 1}
            low: {type: number}
            high: {type: number}
            axis: {enum: [x, z]}
        - type: object
          additionalProperties: false
          required: [kind, n, low, high]
          properties:
            kind: {const: random_xz}
            n: {type: integer, minimum: 1}
            low: {type: number, minimum: 0}
            high: {type: number, minimum: 0}
            seed: {type: integer, minimum: 0}
  mesh:
    type: object
    additionalProperties: false
    properties:
      batch_states: {type: integer, minimum: 1, default: 64}
      max_states: {type: [integer, "null"], minimum: 1, default: 3000000}
      max_seconds: {type: [number, "null"], exclusiveMinimum: 0, default: null}
      checkpoint_seconds: {type: number, exclusiveMinimum: 0, default: 300}
  table_mesh_sizes:
    type: object
    additionalProperties: false
    required: [profile, boxes]
    properties:
      profile: {$ref: "#/definitions/profile_name"}
      strength: {$ref: "#/definitions/strength", default: 1}
      boxes: {$ref: "#/definitions/boxes"}
      pooled_scale:
        type: boolean
        default: false
        description: "also Table I with every ARS agent boxed in one pooled scale (tables/mesh_sizes_pooled)"
      pooled_regimes:
        type: array
        items: {$ref: "#/definitions/regime"}
        minItems: 1
        uniqueItems: true
        default: [standard, standard_noise, fractal, fractal_noise]
        description: >-
          the regimes whose agents' state statistics make the pooled scale (those of ars.regimes): the
          paper's four by default, so adding a control regime boxes it in the same units without
          changing them
  best:
    type: object
    additionalProperties: false
    required: [box]
    properties:
      box: {$ref: "#/definitions/box"}
  larger_meshes:
    type: object
    additionalProperties: false
    required: [profile, agents]
    properties:
      profile: {$ref: "#/definitions/profile_name"}
      strength: {$ref: "#/definitions/strength", default: 1}
      agents:
        type: array
        items:
          type: object
          additionalProperties: false
          required: [agent, boxes]
          properties:
            agent: {$ref: "#/definitions/agent"}
            boxes: {$ref: "#/definitions/boxes"}
      per_seed:
        type: object
        description: "Table II on every seed of these regimes (the first two are tested seed by seed)"
        additionalProperties: false
        required: [regimes, profile, boxes]
        properties:
          regimes: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/definitions/regime"}}
          profile: {$ref: "#/definitions/profile_name"}
          boxes: {$ref: "#/definitions/boxes"}
  trajectory:
    type: object
    additionalProperties: false
    properties:
      steps: {type: integer, minimum: 201, default: 10000}
      transient: {type: integer, minimum: 0, default: 200}
      seed: {type: integer, minimum: 0, default: 0}
  high_res:
    type: object
    additionalProperties: false
    required: [agent, profile, box]
    properties:
      agent: {$ref: "#/definitions/agent"}
      profile: {$ref: "#/definitions/profile_name"}
      strength: {$ref: "#/definitions/strength", default: 1}
      box: {$ref: "#/definitions/box"}
  pca:                 # the failure-state PCA figure's mesh (default: high_res's): one that has failures
    type: object
    additionalProperties: false
    required: [agent, profile, strength, box]
    properties:
      agent: {$ref: "#/definitions/agent"}
      profile: {$ref: "#/definitions/profile_name"}
      strength: {$ref: "#/definitions/strength"}
      box: {$ref: "#/definitions/box"}
  mfpt:
    type: object
    additionalProperties: false
    required: [agent, profile, strengths, boxes]
    properties:
      agent: {$ref: "#/definitions/agent"}
      profile: {$ref: "#/definitions/profile_name"}
      strengths: {type: array, items: {$ref: "#/definitions/strength"}, minItems: 1, uniqueItems: true}
      caps: {type: array, items: {type: integer, minimum: 1}, minItems: 1}
      boxes: {$ref: "#/definitions/boxes"}
      estimators: {$ref: "#/definitions/estimator_list"}
      # the paper estimator's mesh of these cases at the coarsest box also built on other draws of a random
      # profile's push set (its seed + 1, + 2, ...; the push-set Monte Carlo's): how far the estimate moves with the draw
      mesh_draws: {type: integer, minimum: 0, default: 0}
  estimators:
    type: object
    propertyNames: {$ref: "#/definitions/estimator_name"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [samples_per_box, pushes_per_sample]
      properties:
        samples_per_box: {type: integer, minimum: 1}
        pushes_per_sample: {type: integer, minimum: 1}
        push_seed: {type: integer, minimum: 0, default: 0}
  posterior:
    type: object
    additionalProperties: false
    properties:
      draws: {type: integer, minimum: 10, default: 200}
  chain:
    type: object
    additionalProperties: false
    properties:
      start: {enum: [seed_states, seed_boxes], default: seed_states}  # fracmesh.experiments.CHAIN_STARTS
  convergence:
    type: object
    additionalProperties: false
    properties:
      estimators: {$ref: "#/definitions/estimator_list"}
      analyses: {type: string, minLength: 1}  # read the cases' analyses from here (reference): no mesh job
      cases:
        type: array
        items:
          type: object
          additionalProperties: false
          required: [agent, strength, profiles, boxes]
          properties:
            agent: {$ref: "#/definitions/agent"}
            strength: {$ref: "#/definitions/strength"}
            profiles: {type: array, items: {$ref: "#/definitions/profile_name"}, minItems: 1, uniqueItems: true}
            boxes: {$ref: "#/definitions/boxes"}
            estimators: {$ref: "#/definitions/estimator_list"}  # this case's, instead of convergence.estimators
            rollouts: {type: integer, minimum: 2}
            cap: {type: integer, minimum: 1}
  montecarlo:
    type: object
    additionalProperties: false
    properties:
      rollouts: {type: integer, minimum: 2, default: 2500}
      cap: {type: integer, minimum: 1, default: 2000}
      seed: {type: integer, minimum: 0, default: 0}
      # other draws of a random profile's push set (its seed + 1, + 2, ...), each with its own push-set
      # Monte Carlo: how much the MFPT decomposition's push-set factor varies from one draw to the next
      pushset_draws: {type: integer, minimum: 0, default: 0}
  robustness:
    type: object
    additionalProperties: false
    required: [agents, profile, box, strengths]
    properties:
      agents: {type: array, items: {$ref: "#/definitions/agent"}, minItems: 1}
      profile: {$ref: "#/definitions/profile_name"}
      box: {$ref: "#/definitions/box"}
      strengths: {type: array, items: {$ref: "#/definitions/strength"}, minItems: 1, uniqueItems: true}
      rollouts: {type: integer, minimum: 2, default: 200}
      # with it, each strength's fresh-push Monte Carlo adds rollouts where the first `rollouts` fell early, up to
      # max_rollouts in all and rollouts x cap apexes (a safe strength's cost): fracmesh.montecarlo.second_stage
      max_rollouts: {type: integer, minimum: 2}
      cap: {type: integer, minimum: 1, default: 1000}
      # each strength's mesh also built on other draws of a random profile's push set (as mfpt.mesh_draws):
      # whether a mesh that never fails, or one far from Monte Carlo, is so only on its own draw of pushes
      mesh_draws: {type: integer, minimum: 0, default: 0}
      # the estimators of each strength's mesh: paper (Algorithm 1 on the profile's push set, the sweep's main
      # columns) and any of config `estimators` beside it, at the same box
      estimators: {$ref: "#/definitions/estimator_list"}
  results_page:
    type: object
    additionalProperties: false
    default: {}
    properties:
      title: {type: string, default: "fracmesh results"}
      intro: {type: [string, "null"], default: null}
      notes: {type: [string, "null"], default: report/differences.md}
required: [ars, sb3, apex, seed_states, profiles, mesh, table_mesh_sizes, best, larger_meshes, trajectory, high_res, mfpt, montecarlo, robustness]
