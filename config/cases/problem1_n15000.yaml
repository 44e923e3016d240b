# Paper problem 1 (Sec. 4.1): equal properties, equal inlet velocities of 1 cm/s,
# h1_inlet = 0.3 W, 15000 particles in the 500 um x 100 um channel.
scene: channel
models: "developing flow from a plug inlet; equal densities and viscosities; gravity off (microchannel)"
W: 1.0e-4
L: 5.0e-4
particles: 15000
h1_inlet: 0.3
u1_inlet: 0.01
u2_inlet: 0.01
rho1: 1000.0
rho2: 1000.0
mu1: 1.0e-3
mu2: 1.0e-3
courant: 0.2
viscosity: implicit
threads: 2
# Steady test: the change between two window means reads about 0.003 from particle noise
# alone in a developed channel at 2e4 particles (measured; two quarter-window samples
# read 0.004-0.006), so the tolerance sits above that floor.
steady_tol: 0.005
