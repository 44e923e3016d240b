"""The per-particle updates of a step, each one compiled loop.

Written as numpy expressions they were about twenty passes over the particle arrays, a
tenth of the step at 2e4 particles; here each stage is one pass, with the arithmetic in
the same order as the expressions it replaced (the results are bitwise the same).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .particles import DUMMY, WALL


@njit(cache=True)
def implicit_mass(rho, history, rows, bdf2, dt):
    """The diagonal mass term rho/dt of the implicit viscous system: 3/2 rho/dt with
    BDF2 where a particle has a step of history, rho/dt (backward Euler) otherwise."""
    mass = np.empty(rows.size)
    for k in range(rows.size):
        i = rows[k]
        c = 1.5 if (bdf2 and history[i]) else 1.0
        mass[k] = c * rho[i] / dt
    return mass


@njit(cache=True)
def implicit_system(u, v, u_prev, v_prev, du_visc, dv_visc, rho, history, rows, bdf2, dt,
                    kx, ky, force_x, force_y):
    """Right-hand side and first guess of the implicit viscous prediction (2.11).

    BDF2: (3 u* - 4 u^n + u^(n-1)) / (2 dt) = ..., so the inertia is
    rho (4 u^n - u^(n-1)) / (2 dt) against the mass 3/2 rho / dt; a particle without
    history takes backward Euler.  kx, ky are the known parts of the operator (buffer
    and wall velocities), force_x, force_y the forces per volume of each row.  The guess
    is the last step's viscous increment added to u^n: in a settling flow it barely
    changes."""
    n = rows.size
    rhs = np.empty((n, 2))
    guess = np.empty((n, 2))
    for k in range(n):
        i = rows[k]
        r = rho[i]
        if bdf2 and history[i]:
            iu = 0.5 * (4 * u[i] - u_prev[i]) * r / dt
            iv = 0.5 * (4 * v[i] - v_prev[i]) * r / dt
        else:
            iu = u[i] * r / dt
            iv = v[i] * r / dt
        rhs[k, 0] = iu + kx[k] + force_x[k]
        rhs[k, 1] = iv + ky[k] + force_y[k]
        guess[k, 0] = u[i] + du_visc[i]
        guess[k, 1] = v[i] + dv_visc[i]
    return rhs, guess


@njit(cache=True)
def store_prediction(solution, u, v, du_visc, dv_visc, rows):
    """u*, v* from the solve's solution, and the increment the next guess starts from."""
    n = rows.size
    us, vs = np.empty(n), np.empty(n)
    for k in range(n):
        i = rows[k]
        us[k] = solution[k, 0]
        vs[k] = solution[k, 1]
        du_visc[i] = us[k] - u[i]
        dv_visc[i] = vs[k] - v[i]
    return us, vs


@njit(cache=True)
def divergence_velocities(u, v, us, vs, rows, kind):
    """The velocities the pressure source's divergence reads: u* on the fluid rows, the
    buffers' own, and every wall and dummy particle at rest.

    Upstream of the inlet plane the walls carry the plug for the viscous term alone
    (viscosity.py: no friction acts before the plane).  Read by the divergence, that
    plug beside the slower fluid at the inlet corners is a convergence the fluid does
    not have, and the pressure answered it by emptying the corners and driving their
    fluid on (docs/design.md section 3 has the measurement)."""
    us_all = u.copy()
    vs_all = v.copy()
    for i in range(u.size):
        if kind[i] == WALL or kind[i] == DUMMY:
            us_all[i] = 0.0
            vs_all[i] = 0.0
    for k in range(rows.size):
        us_all[rows[k]] = us[k]
        vs_all[rows[k]] = vs[k]
    return us_all, vs_all


@njit(cache=True)
def predicted_positions(x, y, u, us, vs, rows, buffer_rows, dt, periodic, L):
    """r* = r^n + dt u* (Fig. 4 step 3; the buffers move at their own velocity), and the
    largest distance any particle moved."""
    xs, ys = x.copy(), y.copy()
    fastest = 0.0
    for k in range(rows.size):
        i = rows[k]
        xs[i] += dt * us[k]
        ys[i] += dt * vs[k]
        if periodic:
            xs[i] %= L
        fastest = max(fastest, np.sqrt(us[k] * us[k] + vs[k] * vs[k]))
    buffer_fastest = 0.0
    for k in range(buffer_rows.size):
        i = buffer_rows[k]
        xs[i] += dt * u[i]
        buffer_fastest = max(buffer_fastest, abs(u[i]))
    return xs, ys, dt * max(fastest, buffer_fastest)


@njit(cache=True)
def apply_shift(x, y, u, v, rows, dx, dy, du, dv, fluid_rows, periodic, L, inlet_x):
    """Move the shifted particles and carry their velocity with them; returns the
    largest shift.  In a channel fluid stays downstream of the inlet plane (the buffer
    is not its to fill)."""
    largest = 0.0
    for k in range(rows.size):
        i = rows[k]
        x[i] += dx[k]
        y[i] += dy[k]
        largest = max(largest, np.sqrt(dx[k] * dx[k] + dy[k] * dy[k]))
        if periodic:
            x[i] %= L
    if not periodic:
        for k in range(fluid_rows.size):
            i = fluid_rows[k]
            x[i] = max(x[i], inlet_x)
    for k in range(rows.size):
        i = rows[k]
        u[i] += du[k]
        v[i] += dv[k]
    return largest


@njit(cache=True)
def correct(xs, ys, us, vs, gx, gy, u, v, u_prev, v_prev, rho, pressure_kick, rows, dt,
            kick_averaging, track_kick, periodic, L):
    """The projection u^{n+1} = u* - dt/rho grad p (2.15), r^{n+1} = r* + dt (u^{n+1} -
    u*); u^n becomes BDF2's history.  With `track_kick`, each particle's running mean of
    the pressure kick (the consistent scheme's wall condition needs the mean kick, not
    its particle-scale noise)."""
    u_prev[:] = u
    v_prev[:] = v
    for k in range(rows.size):
        i = rows[k]
        r = rho[i]
        u_new = us[k] - dt / r * gx[k]
        v_new = vs[k] - dt / r * gy[k]
        if track_kick:
            pressure_kick[i] += kick_averaging * (u_new - us[k] - pressure_kick[i])
        xs[i] += dt * (u_new - us[k])
        ys[i] += dt * (v_new - vs[k])
        if periodic:
            xs[i] %= L
        u[i] = u_new
        v[i] = v_new
