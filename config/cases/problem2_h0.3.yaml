# Paper problem 2 (Sec. 4.2, Fig. 8): equal properties, equal flow rates Q1 = Q2,
# inlet interface at h1_inlet = 0.3 W; the developed interface is 0.5 W for every inlet height.
scene: channel
models: "developing flow from a plug inlet; equal densities and viscosities; gravity off (microchannel)"
W: 1.0e-4
L: 5.0e-4
particles: 20000
h1_inlet: 0.3
q_ratio: 1.0
u_mean: 0.01
rho1: 1000.0
rho2: 1000.0
mu1: 1.0e-3
mu2: 1.0e-3
courant: 0.2
viscosity: implicit
# The viscous solve to 1e-5 (default 1e-6): its error is then 4e-8 m/s rms at 2e4
# particles in problems 1 and 3, against a 1e-10 solve, a thousandth of the particle noise
# (about 4e-5 m/s); 15 / 39 iterations a step against 20 / 51, and the channel's
# two-level pressure solve takes the same 12.7 / 12.0 iterations either way (measured).
viscous_tol: 1.0e-5
threads: 2
# Steady test: the change between two window means reads about 0.003 from particle noise
# alone in a developed channel at 2e4 particles (measured; two quarter-window samples
# read 0.004-0.006), so the tolerance sits above that floor.
steady_tol: 0.005
