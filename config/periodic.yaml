# Fully developed validation: periodic in x (no inlet or outlet is needed for a fully
# developed question), the shortest period the kernel allows, no gravity (microchannel).
scene: periodic
models: "fully developed two-layer flow; periodic in x; gravity off; equal densities"
W: 1.0e-4
w_over_l0: 50
h1_inlet: 0.5
rho1: 1000.0
rho2: 1000.0
mu1: 1.0e-3
mu2: 1.0e-3
u_mean: 0.01
courant: 0.2
viscosity: implicit
threads: 2
