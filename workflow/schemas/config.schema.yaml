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
  studies:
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
          enum: [particles, w_over_l0, h1_inlet, mu_ratio, q_ratio, u_mean, courant,
                 re_over_l0, re_laplacian_over_l0, mixed_gamma, pressure_tol, L]
        values:
          type: array
          minItems: 1
          items:
            type: number
            exclusiveMinimum: 0
        fixed:
          type: object
