"""How the developed two-layer flow answers a disturbance: the eigenmodes of the
Navier-Stokes equations linearised about the exact profile (exact.py), steady and
decaying downstream (how fast the developing region ends), or travelling along the
interface (how long its waves live).

A steady disturbance psi' = phi(y) exp(i k x) obeys in each layer the Orr-Sommerfeld
equation at zero frequency,

    i k [U (phi'' - k^2 phi) - U'' phi] = nu_j (phi'''' - 2 k^2 phi'' + k^4 phi),

with no slip at both plates (phi = phi' = 0).  At the interface y = h, displaced by
eta exp(i k x), the steady kinematic condition U(h) eta_x = v' gives
phi(h) = -U(h) eta, and the conditions are: v continuous; u continuous on the displaced
interface, [phi'] = -eta [U']; tangential stress, [mu (phi'' + k^2 phi)] = 0 (the
base flow's mu U'' is the same in both layers, so eta drops out); normal stress,
[mu (phi''' - 3 k^2 phi') - i rho k (U phi' - U' phi)] = 0 (the base pressure is
uniform across the channel).  A mode with Im k > 0 decays downstream as
exp(-Im k x); the slowest of them sets how long the developing region is.

A travelling disturbance psi' = phi(y) exp(i k (x - c t)) obeys the same equations with
U - c for U wherever U carries the disturbance (c = 0 is the steady problem).  For real
k the interface mode's phase speed c is real in creeping flow, where nothing restores a
displaced interface without surface tension or gravity; inertia makes Im c small and of
either sign (Yih 1967: a viscosity jump can make the long waves grow).  As
k -> 0 c tends to dQ1/dh, the speed at which a change of the interface height carries
the lower layer's flow rate (lubrication); as k grows, to U(h), the interface's own
velocity.  With mu1 = mu2 the interface is a material line, carried at U(h).

The eigenvalues k are found twice: all at once from a Chebyshev collocation of both
layers as a quartic matrix eigenproblem (coarse, and with spurious roots), and each of
the slowest then polished as a root of the 4 x 4 matching determinant of solutions shot
from the two plates, which has neither the collocation's conditioning nor its spurious
roots; the one-fluid roots of channels as wide as W and as each layer start the
polishing too.  Everything is scaled by W, the mean velocity and rho; the Reynolds number is
rho U W / mu2.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from ..exact import developed_solution

# Points per layer of the collocations whose roots start the polishing.  The fourth
# derivative's rounding grows as n^8: a layer of 0.1 W lost its slowest root from
# n = 24 on, while n = 12-16 still held it to 1e-2.  The two sets are pooled.
COLLOCATION_POINTS = (12, 16)
STOKES_ROOTS = (2.2507 + 4.2124j, 2.7687 + 7.4977j)  # one fluid, even and odd, per W
SHOOTING_STEPS_PER_W = 800  # classical Runge-Kutta; |k| dy <= 0.02 for |k| <= 15


def _base(h, mu_ratio, reynolds):
    """Layer viscosities (1/Re scaled) and U, U', U'' of layer j at y."""
    mu = (mu_ratio / reynolds, 1.0 / reynolds)
    sol = developed_solution(1.0, mu[0], mu[1], h=h, mean_velocity=1.0)
    a = (sol.a1, sol.a2)
    b = (0.0, sol.b2)

    def U(y, j):
        return -sol.G * y**2 / (2 * mu[j]) + a[j] * y + b[j]

    def dU(y, j):
        return -sol.G * y / mu[j] + a[j]

    def d2U(y, j):
        return -sol.G / mu[j] + 0.0 * y

    return mu, U, dU, d2U


def _chebyshev(n, lo, hi):
    """Gauss-Lobatto points on [lo, hi], ascending, and the differentiation matrix."""
    x = np.cos(np.pi * np.arange(n + 1) / n)
    c = np.hstack([2.0, np.ones(n - 1), 2.0]) * (-1.0) ** np.arange(n + 1)
    dx = x[:, None] - x[None, :]
    D = np.outer(c, 1.0 / c) / (dx + np.eye(n + 1))
    D -= np.diag(D.sum(axis=1))
    y = lo + (x + 1.0) * (hi - lo) / 2.0
    return y[::-1], (D * 2.0 / (hi - lo))[::-1, ::-1]


def _collocation_roots(h, mu_ratio, reynolds, n):
    """All finite eigenvalues k of the collocated problem (starting values)."""
    mu, U, dU, d2U = _base(h, mu_ratio, reynolds)
    size = 2 * (n + 1)
    A = [np.zeros((size, size), complex) for _ in range(5)]  # sum_m k^m A_m phi = 0
    layers = []
    for j, (lo, hi) in enumerate(((0.0, h), (h, 1.0))):
        y, D = _chebyshev(n, lo, hi)
        D2 = D @ D
        s = slice(j * (n + 1), (j + 1) * (n + 1))
        Uy, Uyy = np.diag(U(y, j)), np.diag(d2U(y, j))
        # the equation divided by nu_j keeps both layers' rows of one size
        A[0][s, s] = D2 @ D2
        A[1][s, s] = -1j * (Uy @ D2 - Uyy) / mu[j]
        A[2][s, s] = -2.0 * D2
        A[3][s, s] = 1j * Uy / mu[j]
        A[4][s, s] = np.eye(n + 1)
        layers.append((np.arange(size)[s], D, D2, D2 @ D))
    (i1, D1, D1_2, D1_3), (i2, D2_, D2_2, D2_3) = layers
    for r in (i1[0], i1[1], i1[-1], i1[-2], i2[0], i2[1], i2[-1], i2[-2]):
        for M in A:
            M[r, :] = 0.0
    e1, e2 = i1[-1], i2[0]  # the interface point of each layer
    A[0][i1[0], i1[0]] = 1.0  # phi = 0 and phi' = 0 at both plates
    A[0][i1[1], i1] = D1[0]
    A[0][i2[-1], i2[-1]] = 1.0
    A[0][i2[-2], i2] = D2_[-1]
    A[0][i1[-1], e1], A[0][i1[-1], e2] = 1.0, -1.0  # v continuous
    jump = (dU(h, 1) - dU(h, 0)) / U(h, 0)
    A[0][i1[-2], i1] += D1[-1]  # u continuous on the displaced interface
    A[0][i1[-2], i2] -= D2_[0]
    A[0][i1[-2], e1] += jump
    A[0][i2[0], i1] += mu[0] * D1_2[-1]  # tangential stress
    A[0][i2[0], i2] -= mu[1] * D2_2[0]
    A[2][i2[0], e1] += mu[0]
    A[2][i2[0], e2] -= mu[1]
    for sign, idx, d1, d3, e, j in ((1.0, i1, D1[-1], D1_3[-1], e1, 0),
                                    (-1.0, i2, D2_[0], D2_3[0], e2, 1)):  # normal stress
        A[0][i2[1], idx] += sign * mu[j] * d3
        A[2][i2[1], idx] -= sign * 3.0 * mu[j] * d1
        A[1][i2[1], idx] -= sign * 1j * U(h, j) * d1
        A[1][i2[1], e] += sign * 1j * dU(h, j)
    Z, I = np.zeros((size, size)), np.eye(size)
    left = np.block([[Z, I, Z, Z], [Z, Z, I, Z], [Z, Z, Z, I], [-A[0], -A[1], -A[2], -A[3]]])
    right = np.block([[I, Z, Z, Z], [Z, I, Z, Z], [Z, Z, I, Z], [Z, Z, Z, A[4]]])
    k = sla.eig(left, right, right=False)
    return k[np.isfinite(k) & (np.abs(k) < 100.0)]


def _propagator(k, nu, U, d2U, start, end):
    """The 4 x 4 map of phi and its first three derivatives from start to end:
    classical Runge-Kutta on the linear system z' = A(y) z, each step's map formed for
    all steps at once and multiplied up pairwise."""
    steps = max(20, int(np.ceil(SHOOTING_STEPS_PER_W * abs(end - start))))
    dy = (end - start) / steps
    y = start + dy * np.arange(steps)

    def A(yy):
        a = np.zeros((yy.size, 4, 4), complex)
        a[:, 0, 1] = a[:, 1, 2] = a[:, 2, 3] = 1.0
        a[:, 3, 0] = -k**4 - 1j * k / nu * (k * k * U(yy) + d2U(yy))
        a[:, 3, 2] = 2 * k * k + 1j * k / nu * U(yy)
        return a

    a0, am, a1 = A(y), A(y + dy / 2), A(y + dy)
    am_a0 = am @ a0
    am2 = am @ am
    step = (np.eye(4) + dy / 6 * (a0 + 4 * am + a1
                                  + dy * (am_a0 + am2 + a1 @ am)
                                  + dy**2 / 2 * (am @ am_a0 + a1 @ am2)
                                  + dy**3 / 4 * (a1 @ am @ am_a0)))
    while step.shape[0] > 1:  # later steps to the left
        if step.shape[0] % 2:
            step = np.concatenate([step, np.eye(4)[None]])
        step = step[1::2] @ step[0::2]
    return step[0]


def matching_determinant(k, h, mu_ratio, reynolds, speed=0.0) -> complex:
    """det of the four interface conditions on the two solutions shot from each plate
    (phi = phi' = 0 there, and the second or the third derivative 1); zero where k is
    an eigenvalue for the phase speed `speed` (0: a steady mode)."""
    mu, U, dU, d2U = _base(h, mu_ratio, reynolds)
    M = np.zeros((4, 4), complex)
    for j, start in enumerate((0.0, 1.0)):
        nu, k2 = mu[j], k * k
        p, p1, p2, p3 = _propagator(k, nu, lambda y: U(y, j) - speed, lambda y: d2U(y, j),
                                    start, h)[:, 2:]
        sign = 1.0 if j == 0 else -1.0
        cols = slice(2 * j, 2 * j + 2)
        M[0, cols] = sign * p
        M[1, cols] = sign * p1
        if j == 0:  # [phi'] = -eta [U'] with eta = -phi(h) / (U(h) - c)
            M[1, cols] += (dU(h, 1) - dU(h, 0)) / (U(h, 0) - speed) * p
        M[2, cols] = sign * nu * (p2 + k2 * p)
        M[3, cols] = sign * (nu * (p3 - 3 * k2 * p1)
                             - 1j * k * ((U(h, j) - speed) * p1 - dU(h, j) * p))
    return complex(np.linalg.det(M))


def _secant(f, z0, first_step=1e-4, iterations=30):
    """Complex secant on f from z0 (its second point first_step away, relatively);
    None if it does not settle."""
    a, b = z0, z0 * (1 + first_step) + first_step * 1j
    fa, fb = f(a), f(b)
    for _ in range(iterations):
        if fb == fa:
            return None
        a, fa, b = b, fb, b - fb * (b - a) / (fb - fa)
        fb = f(b)
        if abs(b - a) < 1e-10 * max(1.0, abs(b)):
            return b
    return None


def _polish(k0, args):
    """The steady mode's k from k0; None if the secant does not settle."""
    return _secant(lambda k: matching_determinant(k, *args), k0)


def downstream_modes(h: float, mu_ratio: float, reynolds: float, count: int = 2) -> np.ndarray:
    """The `count` slowest modes that decay downstream (Im k > 0): eigenvalues k per W,
    slowest first; modes of real k != 0 come in pairs +-Re k, of which one is given, and
    a monotone mode has Re k = 0 exactly.

    h: the developed interface height / W; mu_ratio: mu1 / mu2; reynolds: rho U W / mu2
    with U the mean velocity.  The collocations' roots are polished in order of Im k
    until `count` are found and no start is left below 1.5 times the last one's Im k."""
    args = (h, mu_ratio, reynolds)
    # besides the collocations' roots, the creeping one-fluid roots of a channel as wide
    # as W or as either layer: a thin viscous layer's collocation can miss the slowest
    # mode (mu1/mu2 = 100, h = 0.1, Re = 0.01), which sits near the wide layer's root
    start = [root / width for width in (1.0, h, 1.0 - h) for root in STOKES_ROOTS]
    for n in COLLOCATION_POINTS:
        roots = _collocation_roots(*args, n)
        roots = roots[roots.imag > 1e-3]
        for k0 in np.abs(roots.real) + 1j * roots.imag:  # one of each +-Re k pair
            if all(abs(k0 - s) > 1e-2 * abs(k0) for s in start):
                start.append(k0)
    found = []
    for k0 in sorted(start, key=lambda z: z.imag):
        if len(found) >= count and k0.imag > 1.5 * found[count - 1].imag:
            break
        k = _polish(complex(k0), args)
        if k is None or k.imag <= 1e-6:
            continue
        # a monotone mode's Re k polishes to rounding (1e-19): give it as 0
        k = complex(abs(k.real) if abs(k.real) > 1e-8 * abs(k) else 0.0, k.imag)
        if all(abs(k - f) > 1e-6 * max(1.0, abs(k)) for f in found):
            found.append(k)
            found.sort(key=lambda z: z.imag)
    if len(found) < count:
        raise RuntimeError(f"found {len(found)} of the {count} slowest downstream modes "
                           f"(h = {h}, mu1/mu2 = {mu_ratio}, Re = {reynolds})")
    return np.array(found[:count])


# k steps of the continuation that follows the interface mode from the long-wave limit,
# each started from the line through the last two speeds; a root further than
# _WAVE_JUMP from that start is taken for another mode, and the step is halved and
# tried again (the interface mode's speed changes by up to 0.9 per unit k at mu1/mu2 =
# 100, Re = 1, h = 0.72: from 2.85 at k -> 0 to 0.90 at 10 / W)
WAVE_CONTINUATION_STEP = 0.2
_WAVE_JUMP = 0.02
_WAVE_MIN_STEP = 1e-3
# the secant's first step in c: short waves sit in the interface's layer, and there the
# determinant changes tenfold within 1e-4 of the root (mu1/mu2 = 0.1, k = 20 / W)
WAVE_SECANT_STEP = 1e-7


def interface_waves(h: float, mu_ratio: float, reynolds: float,
                    wavenumbers) -> np.ndarray:
    """The interface mode's complex phase speed c (per mean velocity) at each of the
    real `wavenumbers` (per W, positive): a wave of the interface travels at the real
    part of c and grows as exp(k Im(c) t) (t in W over the mean velocity).

    Followed from k -> 0, where c = dQ1/dh of the developed flow (module docstring), in
    steps of WAVE_CONTINUATION_STEP.  h, mu_ratio, reynolds as for downstream_modes."""
    ks = np.asarray(wavenumbers, dtype=float)
    if ks.ndim != 1 or not np.all(ks > 0):
        raise ValueError("interface_waves: wavenumbers must be positive")
    mu, U, _, _ = _base(h, mu_ratio, reynolds)
    if mu_ratio == 1.0:  # a material line: no disturbance flow, carried at U(h)
        return np.full(ks.size, complex(U(h, 0)))
    args = (h, mu_ratio, reynolds)

    def lower_flow(height):
        return developed_solution(1.0, *mu, h=height, mean_velocity=1.0).flow_rates[0]

    dh = 1e-6
    speed = complex((lower_flow(h + dh) - lower_flow(h - dh)) / (2 * dh))
    path = [(0.0, speed)]  # (k, c) along the continuation
    out = np.empty(ks.size, complex)
    step = WAVE_CONTINUATION_STEP
    for i in np.argsort(ks):
        while path[-1][0] < ks[i] * (1 - 1e-12):
            k = min(path[-1][0] + step, ks[i])
            guess = path[-1][1]
            if len(path) > 1:  # on the line through the last two
                (k0, c0), (k1, c1) = path[-2:]
                guess = c1 + (c1 - c0) * (k - k1) / (k1 - k0)
            c = _secant(lambda s: matching_determinant(k, *args, speed=s), guess,
                        first_step=WAVE_SECANT_STEP)
            if c is None or abs(c - guess) > _WAVE_JUMP:
                step /= 2
                if step < _WAVE_MIN_STEP:
                    raise RuntimeError(f"interface_waves lost the interface mode at k = "
                                       f"{k:.3g} / W (h = {h}, mu1/mu2 = {mu_ratio}, "
                                       f"Re = {reynolds})")
                continue
            path.append((k, c))
            step = min(2 * step, WAVE_CONTINUATION_STEP)
        out[i] = path[-1][1]
    return out
