# A small study for the SLURM check in CI (.ci/run): two coarse channel cases and their grid
# references as cluster jobs; the gathered dataset, Fig. 8 and the summary on the node
# that submits them (localrules).
threads: 1
overrides: {L: 2.0e-4, steady_tol: 0.02}
reference_rows: {one_fluid: [20, 40, 80]}
studies:
  inlet_height:
    base: config/cases/problem2.yaml
    parameter: h1_inlet
    values: [0.3, 0.7]
    fixed: {particles: 500}
