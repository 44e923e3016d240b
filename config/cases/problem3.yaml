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
courant: 0.2
viscosity: implicit
# The viscous solve to 1e-5 (default 1e-6): its error is then 4e-8 m/s rms at 2e4
# particles in problems 1 and 3, against a 1e-10 solve, a thousandth of the particle noise
# (about 4e-5 m/s); 15 / 39 iterations a step against 20 / 51, and the channel's
# two-level pressure solve takes the same 12.7 / 12.0 iterations either way (measured).
viscous_tol: 1.0e-5
# The splitting made consistent (docs/FINDINGS.md, Session 6): streamwise no-slip on the
# end-of-step velocity (removes a wall slip of dt G / rho), and the viscous Laplacian and
# the pressure gradient normalised on each particle's own neighbourhood (the wall rows
# sit compressed, 4.7 % above one particle per l0^2, where the lattice constants give
# them 4.5 % too much pressure force). Measured on 2 threads: RMSEP 0.48 %, interface
# 0.5024 W, against 1.10 % and 0.5007 W with the paper's scheme. Problems 1 and 2 meet
# their targets with the paper's scheme and keep it (problem 1 with these three: RMSEP
# 0.73 % against 0.59 %, a uniform offset from the fluid being denser downstream).
wall_slip_correction: true
laplacian_normalisation: local
gradient_normalisation: corrected
threads: 2
# The outlet buffer (frozen velocities, p = 0) bends this flow's interface down over about
# the last W before it (measured at 1e4 particles: 0.4830 W at 4.875 W with the outlet at
# 5 W, 0.4961 W with it at 7 W), which is where the developed state is read; 1 W of fluid
# past L keeps that out of the analysed channel (at 2e4: 0.4969 W against 0.4924 W,
# RMSEP 1.35 % against 2.18 %, for 1.2x the particles). Problems 1 and 2 meet their
# interface targets without it, so they model none.
outlet_extension: 1.0
# Results must come from fluid that entered during the run: the viscous lower layer moves
# at Q1/h1 = 0.59 U (exact), so it passes L in L/(0.59 U) = 0.085 s, 1.7 flow-through
# times. Stopping at 1.2 (the channel's own minimum) left its interface 0.0033-0.0059 W
# low depending on the step the steady test fired; with this minimum, 0.0006 W
# (2 threads: 6,443 steps, 581 s, RMSEP 1.14 %).
min_time: 0.085
# Steady test: the change between two window means reads about 0.003 from particle noise
# alone in a developed channel at 2e4 particles (measured; two quarter-window samples
# read 0.004-0.006), so the tolerance sits above that floor.
steady_tol: 0.005
