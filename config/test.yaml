# A coarse end-to-end check of the workflow (CI): every study, every figure, in a few
# minutes on two cores. Not for results: 2 W channels at W/l0 of about 16.
threads: 1
overrides: {L: 2.0e-4, steady_tol: 0.02, min_time: 0.0}
reference_rows: {one_fluid: [20, 40, 80], two_fluid: [10, 20, 40]}
studies:
  resolution:
    base: config/cases/problem1.yaml
    parameter: particles
    values: [500, 640]
  inlet_height:
    base: config/cases/problem2.yaml
    parameter: h1_inlet
    values: [0.3, 0.7]
    fixed: {particles: 500}
  properties:
    base: config/cases/problem3.yaml
    parameter: mu_ratio
    values: [10]
    fixed: {q_ratio: 0.4185, particles: 500}
stability:
  viscosities: [implicit, explicit]
  courant: [0.2, 2.0]
  diffusion_number: [0.5, 0.7, 10.0]
  mu_ratio: [1, 10]
  w_over_l0: 12
  max_steps: 300
  channel:
    inlet_velocity: [0.01, 0.1]
    courant: [0.2]
    w_over_l0: 16
    steps: 100
    rmsep_tolerance: 0.05
speed_accuracy:
  base: config/cases/problem1.yaml
  fixed: {L: 2.0e-4, particles: null}
  resolutions: [12, 16]
  default_method: consistent
  methods:
    consistent: {}
    explicit:
      overrides: {viscosity: explicit, diffusion_number: 0.3}
      resolutions: [12]
    paper_pnd:
      overrides: {scheme: paper_pnd}
      resolutions: [12]
