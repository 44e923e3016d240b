# Paper problem 1 (Sec. 4.1): equal properties, equal inlet velocities of 1 cm/s,
# h1_inlet = 0.3 W, 17500 particles in the 500 um x 100 um channel.
scene: channel
models: "developing flow from a plug inlet; equal densities and viscosities; gravity off (microchannel)"
W: 1.0e-4
L: 5.0e-4
particles: 17500
h1_inlet: 0.3
u1_inlet: 0.01
u2_inlet: 0.01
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
