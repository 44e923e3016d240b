$schema: "https://json-schema.org/draft/2020-12/schema"
description: mpsflow workflow configuration (config/config.yaml)
type: object
additionalProperties: false
required: [studies]
properties:
  threads:
    type: integer
    minimum: 1
    maximum: 64
    default: 2
  overrides:
    type: object
    default: {}
  reference_rows:
    type: object
    additionalProperties: false
    default: {}
    properties:
      one_fluid: &grids
        type: array
        minItems: 3
        items: {type: integer, minimum: 10, maximum: 640}
      two_fluid: *grids
  stability:
    type: object
    additionalProperties: false
    required: [viscosities, courant, diffusion_number, mu_ratio]
    properties:
      viscosities:
        type: array
        minItems: 1
        items: {type: string, enum: [implicit, explicit]}
      courant:
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0, maximum: 10}
      diffusion_number:
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0, maximum: 10000}
      mu_ratio:
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0, maximum: 10000}
      ratio_courant: {type: number, exclusiveMinimum: 0, maximum: 10, default: 0.2}
      w_over_l0: {type: integer, minimum: 8, maximum: 200, default: 20}
      max_steps: {type: integer, minimum: 10, maximum: 1000000, default: 2000}
      rmsep_tolerance: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.02}
      channel:
        type: object
        additionalProperties: false
        required: [inlet_velocity, courant]
        properties:
          inlet_velocity:
            type: array
            minItems: 1
            items: {type: number, exclusiveMinimum: 0, maximum: 10}
          courant:
            type: array
            minItems: 1
            items: {type: number, exclusiveMinimum: 0, maximum: 5}
          w_over_l0: {type: integer, minimum: 8, maximum: 200, default: 50}
          steps: {type: integer, minimum: 10, maximum: 100000, default: 600}
          rmsep_tolerance: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.02}
  speed_accuracy:
    type: object
    additionalProperties: false
    required: [base, resolutions, methods]
    properties:
      base: {type: string, pattern: "\\.ya?ml$"}
      fixed: {type: object}
      default_method: {type: string}
      resolutions:
        type: array
        minItems: 2
        items: {type: integer, minimum: 8, maximum: 400}
      methods:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[a-z][a-z0-9_]*$"}
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            overrides: {type: object}
            resolutions:
              type: array
              minItems: 1
              items: {type: integer, minimum: 8, maximum: 400}
  sweep:
    type: object
    additionalProperties: false
    required: [cases, seed]
    properties:
      cases: {type: integer, minimum: 1, maximum: 100000}
      seed: {type: integer, minimum: 0}
      steps: {type: integer, minimum: 1, maximum: 1000000, default: 300}
      timeout_s: {type: number, exclusiveMinimum: 0, default: 1800}
  studies:
    $ref: "#/$defs/study_group"
  robustness:
    $ref: "#/$defs/study_group"
  persistence:
    $ref: "#/$defs/study_group"
  courant:
    $ref: "#/$defs/study_group"
  convergence:
    $ref: "#/$defs/study_group"
$defs:
  study_group:
    type: object
    minProperties: 1
    additionalProperties:
      type: object
      additionalProperties: false
      required: [base, parameter, values]
      properties:
        base:
          type: string
          pattern: "\\.ya?ml$"
        parameter:
          type: string
          enum: [particles, w_over_l0, h1_inlet, mu_ratio, q_ratio, u_mean, u_inlet, courant,
                 re_over_l0, pressure_tol, L, min_time]
        values:
          type: array
          minItems: 1
          items:
            type: number
            exclusiveMinimum: 0
        fixed:
          type: object
