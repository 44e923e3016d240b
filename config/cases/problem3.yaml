# Paper problem 3 (Sec. 4.2, Fig. 9): mu1 = 10 mu2, Q1/Q2 = 0.4185, h1_inlet = 0.7 W;
# developed interface 0.50025 W. Densities equal, so no density contrast is modelled.
scene: channel
models: "developing two-layer flow, viscosity ratio 10; equal densities; gravity off (microchannel); 1 W of fluid past L before the outlet buffer"
W: 1.0e-4
L: 5.0e-4
particles: 20000
h1_inlet: 0.7
q_ratio: 0.4185
u_mean: 0.01
rho1: 1000.0
rho2: 1000.0
mu1: 1.0e-2
mu2: 1.0e-3
