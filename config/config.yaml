# The paper's Section 4 studies. Each study fans out one simulation per value of its
# parameter over a base case file; `snakemake -c2` runs them all, gathers one NetCDF
# dataset per study into results/<study>.nc and draws Figs. 5-9 into results/figures/.
threads: 1            # numba threads per simulation job (Snakemake's `threads`): with -c2,
                      # two one-thread jobs at once beat one two-thread job (1.2x, measured)
overrides: {}         # configuration keys applied to every case (e.g. a coarse test run)
reference_rows: {}    # grids of the grid references, {one_fluid: [...], two_fluid: [...]}
                      # in cells across W; absent: those of mpsflow/reference/dataset.py
studies:
  resolution:         # problem 1: particle count (Figs. 5, 6, 7)
    base: config/cases/problem1.yaml
    parameter: particles
    values: [12500, 15000, 17500, 20000, 22500]
  inlet_height:       # problem 2: Q1 = Q2 at three inlet heights (Fig. 8)
    base: config/cases/problem2.yaml
    parameter: h1_inlet
    values: [0.3, 0.5, 0.7]
  properties:         # problem 3: viscosity ratio at Q1/Q2 = 0.4185 (Fig. 9)
    base: config/cases/problem3.yaml
    parameter: mu_ratio
    values: [10]
    fixed: {q_ratio: 0.4185}
# Extra targets, not part of the main job (snakemake -c2 robustness / persistence /
# courant / convergence): flow rates, viscosity ratios and a case the paper lacks, from
# physical keys only; problems 1 and 3 run on past their steady verdict to five
# flow-through times; problems 1 and 3 at the paper's resolution over the Courant
# number; and problem 3 at the paper's particle count and finer.
robustness:
  velocity_12500:
    base: config/cases/flow_rate.yaml
    parameter: u_inlet
    values: [0.005, 0.01, 0.02, 0.03, 0.05, 0.1]
  velocity_20000:
    base: config/cases/flow_rate.yaml
    parameter: u_inlet
    values: [0.005, 0.01, 0.02, 0.03, 0.05, 0.1]
    fixed: {particles: 20000}
  ratio_12500:
    base: config/cases/flow_rate.yaml
    parameter: mu_ratio
    values: [0.1, 100]
    fixed: {u1_inlet: 0.01, u2_inlet: 0.01}
  ratio_20000:
    base: config/cases/flow_rate.yaml
    parameter: mu_ratio
    values: [0.1, 100]
    fixed: {u1_inlet: 0.01, u2_inlet: 0.01, particles: 20000}
  unequal_inlet:
    base: config/cases/unequal_inlet.yaml
    parameter: particles
    values: [12500]
persistence:
  persistence_problem1:
    base: config/cases/problem1.yaml
    parameter: min_time
    values: [0.075, 0.25]          # 1.5 and 5 flow-through times
    fixed: {particles: 12500}
  persistence_problem3:
    base: config/cases/problem3.yaml
    parameter: min_time
    values: [0.085, 0.25]          # its own minimum: 1.7 flow-through times
    fixed: {q_ratio: 0.4185}
courant:
  courant_problem1:
    base: config/cases/problem1.yaml
    parameter: courant
    values: [0.1, 0.2, 0.3, 0.4]
  courant_problem3:
    base: config/cases/problem3.yaml
    parameter: courant
    values: [0.1, 0.2, 0.3, 0.4]
    fixed: {q_ratio: 0.4185}
convergence:
  convergence_problem3:            # the developing region's convergence in l0 (W/l0 63, 80)
    base: config/cases/problem3.yaml
    parameter: particles
    values: [20000, 32000]
    fixed: {q_ratio: 0.4185}
# Stability study: the periodic channel swept over Courant and diffusion numbers for the
# implicit and the explicit viscosity, and over the viscosity ratio at one Courant
# number; and the developing channel over inlet velocity and Courant number.
# Divergence is an outcome, not a failure.
stability:
  viscosities: [implicit, explicit]
  courant: [0.05, 0.1, 0.2, 0.5, 1.0, 2.0]
  diffusion_number: [0.1, 0.3, 0.5, 0.6, 0.7, 1.0, 3.0, 10.0, 100.0, 1000.0]
  mu_ratio: [1, 10, 100]
  ratio_courant: 0.2
  w_over_l0: 20
  max_steps: 2000
  rmsep_tolerance: 0.02
  channel:            # the developing channel, 2 W at W/l0 = 50, default scheme
    inlet_velocity: [0.005, 0.01, 0.03, 0.1, 0.2]   # m/s: Re 0.5 to 20
    courant: [0.05, 0.1, 0.2, 0.3, 0.4, 0.5]
    w_over_l0: 50
    steps: 600
    rmsep_tolerance: 0.02
# Speed-accuracy study: problem 1 on the 2 W channel (the developing region needs no
# more) over resolution and method choices. Costly methods run only at coarse
# resolutions. A run that diverges is recorded with its cause; the study does not stop.
speed_accuracy:
  base: config/cases/problem1.yaml
  fixed: {L: 2.0e-4, particles: null}
  resolutions: [25, 35, 50, 63, 80]
  default_method: consistent
  methods:
    consistent: {}                 # the default scheme (mpsflow/schemes.py)
    paper:                         # the paper's lattice operators, mixed source
      overrides: {scheme: paper}
      resolutions: [25, 35, 50, 63]
    paper_pnd:                     # the paper's operators and its source, Eq. (2.16)
      overrides: {scheme: paper_pnd}
      resolutions: [25, 35, 50]
    explicit:                      # explicit viscosity at half its stability limit
      overrides: {viscosity: explicit, diffusion_number: 0.3}
      resolutions: [25, 35]
# Case-space sweep (snakemake -c2 sweep): random cases of the physical space a user works
# in (mpsflow/studies/sweep.py), each run by `mpsflow run` for `steps` steps at its own
# thread count and classified; a case that crashes is a fault of mpsflow.
sweep:
  cases: 210
  seed: 46
  steps: 300
  timeout_s: 1800
