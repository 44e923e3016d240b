"""One step of the semi-implicit MPS method (paper Section 2.4, Fig. 4), and its state.

A step, as the stages of `Simulation.step`:
 1. neighbour list at r^n (radius re plus a skin, valid for the whole step); with the
    consistent scheme, particle shifting (shifting.py) and the particle concentration;
 2. viscous prediction u* from Eq. (2.11) with the harmonic-mean viscosity, implicit
    (BDF2 in the consistent scheme, backward Euler in the paper's) or explicit; in the
    consistent scheme it carries the mean pressure force (pressure_force.py), so that
    the pressure of step 4 is the increment over it, and where the viscosities differ it
    takes the Newtonian stress, u and v coupled (viscosity.stress_operator);
 3. temporary positions r* = r^n + dt u*;
 4. number density n* (2.4), pressure Poisson equation with the mixed source (or the
    paper's (2.16)), solved by CG (two-level preconditioner in the channel);
 5. correction u^{n+1} = u* - dt/rho grad p (2.15), r^{n+1} = r* + dt (u^{n+1} - u*);
    the mean pressure force relaxes towards what the kick says is missing;
 6. health check (health.py), then the boundary creates, converts and removes particles.
The scheme (schemes.py) picks the form of each operator; nothing else is optional.
"""
from __future__ import annotations

import time

import numpy as np

from . import gauss_seidel, health, linalg
from .boundary import Events, make_boundary
from .coarse_grid import CoarseGrid
from .memory import keep_freed_memory
from .neighbors import CellGrid
from .operators import gradient, number_density, number_density_divergence
from .particles import FLUID, INFLOW, OUTFLOW
from .pressure_force import MeanPressureForce, mean_force_share
from .pressure import mixed_source, pnd_source, poisson_matrix, surface_particles
from .scene import Scene
from .schemes import SCHEMES
from .shifting import (concentration, lattice_concentration, shift_coefficient,
                       shift_particles)
from .timescales import time_step
from .update import (apply_shift, correct, divergence_velocities, implicit_mass,
                     implicit_system, predicted_positions, store_prediction)
from .viscosity import stress_operator, viscous_operator

SKIN = 0.5  # least neighbour-list margin in l0: the list stays valid for moves up to SKIN/2
SKIN_MAX = 0.75  # past this a longer list costs more than rebuilding it at r*
SKIN_MOVE_MARGIN = 1.2  # this step's largest move over the last step's
PRESSURE_MAXITER = 5000
VISCOUS_MAXITER = 2000
SURFACE_BETA = 0.95  # free-surface threshold of Eq. (2.19), the paper's value
DENSITY_CONTROL_STEPS = 200.0  # relaxation of the particle-density control, in steps
KICK_AVERAGING = 0.05  # relaxation of each particle's mean pressure kick, per step


class Simulation:
    """The particles and everything a step carries to the next."""

    # arrays with one entry per particle, kept aligned when particles come and go
    PER_PARTICLE = ("x", "y", "u", "v", "p", "kind", "phase", "du_visc", "dv_visc",
                    "pressure_kick", "u_prev", "v_prev", "history", "n_star", "entered",
                    "surface_mask")

    def __init__(self, cfg: dict, scene: Scene):
        keep_freed_memory()
        self.cfg = cfg
        self.scene = scene
        self.scheme = SCHEMES[cfg["scheme"]]
        self.boundary = make_boundary(cfg, scene)
        self.x, self.y = scene.x.copy(), scene.y.copy()
        self.u, self.v = scene.u.copy(), scene.v.copy()
        self.kind, self.phase = scene.kind.copy(), scene.phase.copy()
        self.p = np.zeros_like(self.x)
        self.n_star = np.full(self.x.size, scene.n0)  # number density at r* of the last step
        self.du_visc = np.zeros_like(self.x)  # the last viscous increment: the solve's guess
        self.dv_visc = np.zeros_like(self.x)
        # running mean of the streamwise velocity each particle gets from the pressure
        # step (the consistent scheme's wall condition puts no-slip on the velocity
        # after it; in the paper's scheme it stays zero)
        self.pressure_kick = np.zeros_like(self.x)
        self.u_prev, self.v_prev = self.u.copy(), self.v.copy()  # BDF2's history ...
        self.history = np.zeros(self.x.size, np.bool_)  # ... and whether it exists yet
        self.entered = np.zeros(self.x.size, np.bool_)  # fluid that came through the inlet
        self.dt = time_step(cfg, scene)
        self.t, self.step_count = 0.0, 0
        radius = scene.re + SKIN * scene.l0
        # cells for the longest list; table width: 1.6 times the lattice's neighbours
        # within the shortest, and some (a periodic strip may be as short as three
        # radii; its list keeps SKIN)
        self.skin_max = SKIN if scene.periodic else SKIN_MAX
        self.grid = CellGrid(scene.x_min, scene.x_max, -2 * scene.re, scene.W + 2 * scene.re,
                             scene.re + self.skin_max * scene.l0, scene.periodic,
                             int(1.6 * np.pi * (radius / scene.l0) ** 2) + 8)
        self.list_radius = radius
        self.last_move = 0.0  # the largest move of a particle in the last step
        self.gravity = np.array(cfg["gravity"], dtype=float)
        self.counters = {"pressure_iterations": 0, "viscous_iterations": 0,
                         "pressure_unconverged": 0, "viscous_unconverged": 0,
                         "surface_particles_max": 0, "neighbour_rebuilds": 0}
        if self.scheme.density_measure == "concentration":
            self.n_target = self.n_reference = lattice_concentration(cfg["re_over_l0"])
        else:
            self.n_target = self.n_reference = scene.n0
        self.density_ratio = 1.0
        self.stage_seconds: dict = {}
        self.last_pressure_iterations = 0
        self.last_pressure_residual = 0.0
        self.surface_mask = np.zeros(self.x.size, np.bool_)
        self.coarse = None
        if scene.inlet is not None:  # a long channel: the two-level pressure solve
            self.coarse = CoarseGrid(self.boundary.pressure_x_min, scene.outlet.x, -scene.l0,
                                     scene.W + scene.l0, scene.l0,
                                     min(cfg["rho1"], cfg["rho2"]))
        self.mean_force = None  # the periodic box has no mean pressure gradient to carry
        if self.scheme.incremental_pressure and not scene.periodic:
            self.mean_force = MeanPressureForce(self.boundary.outlet_x, scene.W, scene.l0,
                                                mean_force_share(cfg, self.dt, scene.l0))
        self.update_properties()

    # -- particle bookkeeping ---------------------------------------------------------
    def update_properties(self):
        """Per-particle density and viscosity from the phase; index maps of unknowns."""
        c = self.cfg
        self.rho = np.where(self.phase == 1, c["rho1"], c["rho2"]).astype(float)
        self.mu = np.where(self.phase == 1, c["mu1"], c["mu2"]).astype(float)
        self.fluid_rows = np.flatnonzero(self.kind == FLUID).astype(np.int64)
        self.fluid_index = np.full(self.x.size, -1, np.int64)
        self.fluid_index[self.fluid_rows] = np.arange(self.fluid_rows.size)
        self.has_pressure = self.boundary.pressure_participants(self)
        # buffer particles move at their prescribed velocity
        self.buffer_rows = np.flatnonzero((self.kind == INFLOW)
                                          | (self.kind == OUTFLOW)).astype(np.int64)

    def keep_particles(self, keep):
        """Drop the particles where keep is False (every per-particle array)."""
        for name in self.PER_PARTICLE:
            setattr(self, name, getattr(self, name)[keep])

    def add_particles(self, **arrays):
        """Append particles; per-particle arrays not given start at zero."""
        m = len(arrays["x"])
        for name in self.PER_PARTICLE:
            old = getattr(self, name)
            new = arrays.get(name, np.zeros(m, old.dtype))
            setattr(self, name, np.concatenate([old, np.asarray(new, dtype=old.dtype)]))

    def _lap_start(self):
        self._t_lap = time.perf_counter()

    def _lap(self, stage):
        """Wall time of the step's stages, summed (the bench prints them)."""
        now = time.perf_counter()
        self.stage_seconds[stage] = self.stage_seconds.get(stage, 0.0) + now - self._t_lap
        self._t_lap = now

    # -- one step -----------------------------------------------------------------------
    def step(self) -> Events:
        dt = self.dt
        self._lap_start()
        nbrs = self.grid.build(self.x, self.y, self._list_radius())
        self._lap("neighbours")
        # the pressure unknowns: participants not held at p = 0 (kinds do not change
        # within a step)
        self.dirichlet_mask = self.boundary.dirichlet(self)
        unknown_rows = np.flatnonzero(self.has_pressure & ~self.dirichlet_mask).astype(np.int64)
        self.shift_move = 0.0
        density_now = self._shift(nbrs, unknown_rows) if self.scheme.shifting else None
        self._lap("shifting")
        us, vs = self._viscous_prediction(nbrs)
        self._check(health.detect_prediction(us, vs, self.scene.reference_velocity), True)
        self._lap("viscous")
        xs, ys, nbrs_star = self._predicted_positions(us, vs, nbrs)
        self._lap("prediction_positions")
        near = self._pressure(xs, ys, us, vs, nbrs, nbrs_star, unknown_rows, density_now)
        self._lap("pressure")
        self._correct(xs, ys, us, vs, near)
        self.t += dt
        self.step_count += 1
        self._check_health()
        self._lap("correction_health")
        events = self.boundary.after_step(self, dt)
        self.update_properties()
        self._lap("boundary")
        return events

    def _list_radius(self):
        """re plus a skin that holds this step's moves, judged by the last step's: SKIN,
        or up to SKIN_MAX in a channel where particles move further (the upper layer of problem 3
        accelerates to 0.28 l0 a step behind the inlet, and a list rebuilt at r* every
        step cost 5.8 of its 75 ms a step at one thread)."""
        sc = self.scene
        skin = 2.0 * SKIN_MOVE_MARGIN * self.last_move / sc.l0
        self.list_radius = sc.re + min(max(skin, SKIN), self.skin_max) * sc.l0
        return self.list_radius

    def _shift(self, nbrs, rows):
        """Shift the fluid particles among `rows` (shifting.py); returns the particle
        concentration of every one of rows, read in the same pass."""
        sc = self.scene
        coef = shift_coefficient(sc.re, sc.reference_velocity, self.dt)
        dx, dy, du, dv, conc = shift_particles(self.x, self.y, self.u, self.v, self.kind,
                                               self.phase, rows, *nbrs, sc.re, sc.l0, coef,
                                               sc.W, sc.periodic, sc.L)
        self.shift_move = apply_shift(self.x, self.y, self.u, self.v, rows, dx, dy, du, dv,
                                      self.fluid_rows, sc.periodic, sc.L, sc.inlet_x)
        return conc

    def _viscous_prediction(self, nbrs):
        """u* of the fluid rows: Eq. (2.11) with the forces, implicit or explicit."""
        sc, cfg, dt, rows = self.scene, self.cfg, self.dt, self.fluid_rows
        implicit = cfg["viscosity"] == "implicit"
        # BDF2 (second order and L-stable) in the consistent scheme
        bdf2 = self.scheme.bdf2
        mass = (implicit_mass(self.rho, self.history, rows, bdf2, dt) if implicit
                else np.zeros(rows.size))
        coupled = self.scheme.takes_stress(cfg["mu1"], cfg["mu2"])
        if coupled:
            indptr, indices, bxx, bxy, byy, kx, ky = stress_operator(
                self.x, self.y, self.u, self.v, self.kind, self.mu, self.fluid_index, rows,
                *nbrs, sc.re, sc.W, sc.l0, sc.periodic, sc.L, self.pressure_kick,
                sc.inlet_x, mass, min(cfg["mu1"], cfg["mu2"]))
        else:
            indptr, indices, data, kx, ky = viscous_operator(
                self.x, self.y, self.u, self.v, self.kind, self.mu, self.fluid_index, rows,
                *nbrs, sc.re, sc.n0, sc.lam, sc.W, sc.l0, sc.periodic, sc.L,
                self.scheme.local_laplacian, self.pressure_kick, sc.inlet_x, mass)
        rho_f = self.rho[rows]
        force_x = sc.body_force + rho_f * self.gravity[0]
        force_y = rho_f * self.gravity[1]
        if self.mean_force is not None:
            fx, fy = self.mean_force.at(self.x, self.y, rows)
            force_x = force_x + rho_f * fx
            force_y = force_y + rho_f * fy
        if not implicit:
            u_f, v_f = self.u[rows], self.v[rows]
            if coupled:
                k_uv = np.empty((rows.size, 2))
                linalg.block_spmv(indptr, indices, bxx, bxy, byy,
                                  np.column_stack((u_f, v_f)), k_uv)
                ku, kv = k_uv[:, 0], k_uv[:, 1]
            else:
                ku, kv = np.empty_like(u_f), np.empty_like(v_f)
                linalg.spmv(indptr, indices, data, u_f, ku)
                linalg.spmv(indptr, indices, data, v_f, kv)
            return (u_f + dt / rho_f * (kx - ku + force_x),
                    v_f + dt / rho_f * (ky - kv + force_y))
        rhs, guess = implicit_system(self.u, self.v, self.u_prev, self.v_prev, self.du_visc,
                                     self.dv_visc, self.rho, self.history, rows, bdf2, dt,
                                     kx, ky, force_x, force_y)
        # the sweeps share out by strips across x, wider than the operator's reach
        strip, n_strips = gauss_seidel.strips_along(self.x[rows], sc.x_min, sc.x_max, sc.re)
        if coupled:
            it, res = gauss_seidel.pcg_sgs(indptr, indices, bxx, bxy, byy, rhs, guess,
                                           cfg["viscous_tol"], VISCOUS_MAXITER, True, strip,
                                           n_strips)
        else:
            it, res = gauss_seidel.pcg_sgs(indptr, indices, data, data, data, rhs, guess,
                                           cfg["viscous_tol"], VISCOUS_MAXITER, False, strip,
                                           n_strips)
        self.counters["viscous_iterations"] += it
        if res > cfg["viscous_tol"]:
            self.counters["viscous_unconverged"] += 1  # counted and written, not hidden
        return store_prediction(guess, self.u, self.v, self.du_visc, self.dv_visc, rows)

    def _predicted_positions(self, us, vs, nbrs):
        """r* (the buffers move at their prescribed velocity), and the neighbour list
        rebuilt there if a particle moved past half the skin."""
        sc = self.scene
        xs, ys, move = predicted_positions(self.x, self.y, self.u, us, vs, self.fluid_rows,
                                           self.buffer_rows, self.dt, sc.periodic, sc.L)
        # the list was built before the shift: both moves count
        disp = self.shift_move + move
        self.last_move = disp
        if disp > 0.5 * (self.list_radius - sc.re):
            nbrs = self.grid.build(xs, ys, self.list_radius)
            self.counters["neighbour_rebuilds"] += 1
        return xs, ys, nbrs

    def _pressure(self, xs, ys, us, vs, nbrs, nbrs_star, unknown_rows, density_now):
        """Pressure at r*: Eq. (2.16) or the mixed source, solved for the unknowns.
        Returns the pairs within re at r* with their weights (the correction takes
        them)."""
        sc, cfg, dt, sch = self.scene, self.cfg, self.dt, self.scheme
        us_all, vs_all = divergence_velocities(self.u, self.v, us, vs, self.fluid_rows,
                                               self.kind)
        # n* (and the divergence of u*, and the pairs within re) from one pass at r*
        n_star, div, near_start, near_list, near_w = number_density_divergence(
            us_all, vs_all, xs, ys, *nbrs_star, sc.re, sc.n0, sc.periodic, sc.L,
            unknown_rows if sch.source == "mixed" else unknown_rows[:0],
            sch.corrected_gradient)
        self.n_star = n_star
        self._check(health.detect_isolated(xs, ys, n_star, unknown_rows), True)
        is_fluid = self.kind == FLUID
        # both scenes are closed: a particle the free-surface test marks is counted (the
        # monitors report it), never given p = 0
        self.surface_mask = surface_particles(n_star, is_fluid, SURFACE_BETA, sc.n0, xs, ys,
                                              near_start, near_list, sc.re, sc.l0,
                                              sc.periodic, sc.L)
        self.counters["surface_particles_max"] = max(self.counters["surface_particles_max"],
                                                     int(self.surface_mask.sum()))
        pressure_index = np.full(self.x.size, -1, np.int64)
        pressure_index[unknown_rows] = np.arange(unknown_rows.size)
        m_ptr, m_idx, m_data = poisson_matrix(
            xs, ys, self.rho, pressure_index, unknown_rows, self.dirichlet_mask, near_start,
            near_list, sc.re, sc.n0, sc.lam, sc.periodic, sc.L, near_w)
        self.control_density()
        if sch.source == "pnd":
            b = pnd_source(n_star[unknown_rows], self.n_target, dt)
        else:
            if sch.density_measure == "number_density":
                density = number_density(self.x, self.y, *nbrs, sc.re, sc.periodic,
                                         sc.L)[unknown_rows]
            elif density_now is not None:  # from the shifting pass
                density = density_now
            else:
                density = concentration(self.x, self.y, unknown_rows, *nbrs, sc.re, sc.l0,
                                        sc.periodic, sc.L)
            gamma = sch.density_term_weight(dt, sc.l0, sc.reference_velocity)
            b = mixed_source(density, div, self.n_target, dt, gamma)
        singular = not bool(self.dirichlet_mask.any())
        if self.coarse is not None and not singular:
            p_unknown = self.p[unknown_rows].copy()
            it, res = self.coarse.solve_pressure(m_ptr, m_idx, m_data, b, p_unknown,
                                                 cfg["pressure_tol"], PRESSURE_MAXITER, xs,
                                                 ys, unknown_rows)
        else:
            p_unknown = self.p[unknown_rows].copy()
            it, res = linalg.pcg(m_ptr, m_idx, m_data, b, p_unknown, cfg["pressure_tol"],
                                 PRESSURE_MAXITER, singular)
        self.counters["pressure_iterations"] += it
        self.last_pressure_iterations = it
        if res > cfg["pressure_tol"]:
            self.counters["pressure_unconverged"] += 1  # counted and written, not hidden
        self.last_pressure_residual = res
        self.p[:] = 0.0
        self.p[unknown_rows] = p_unknown
        return near_start, near_list, near_w

    def _correct(self, xs, ys, us, vs, near):
        """The pressure gradient, minimum-pressure form (2.7-2.8), and the projection."""
        sc, dt, rows = self.scene, self.dt, self.fluid_rows
        near_start, near_list, near_w = near
        gx, gy = gradient(self.p, self.has_pressure, xs, ys, near_start, near_list, sc.re,
                          sc.n0, sc.periodic, sc.L, rows, True,
                          self.scheme.corrected_gradient, near_w)
        # the mean kick: its particle-scale noise is 0.014 m/s at most against a mean
        # dt G / rho of 2.5e-4 m/s in problem 1
        correct(xs, ys, us, vs, gx, gy, self.u, self.v, self.u_prev, self.v_prev, self.rho,
                self.pressure_kick, rows, dt, KICK_AVERAGING,
                self.scheme.wall_slip_correction, sc.periodic, sc.L)
        if self.mean_force is not None:
            self.mean_force.update(xs, ys, rows, self.u[rows] - us, self.v[rows] - vs, dt,
                                   self.scheme.bdf2)
        self.x, self.y = xs, ys
        self.history[:] = True

    def control_density(self):
        """Hold the particle density, not only the density measure, at its initial value.

        A disordered arrangement reaches the lattice's number density (or concentration)
        at another particle density than the lattice: holding n = n0 let the paper
        scheme's channel fluid expand by about 3 % (19,794 -> 19,046 fluid particles at
        2e4, a developed velocity 5 % high).  An incompressible fluid keeps its volume,
        so the target of the source's density term is nudged (integral control,
        relaxation over DENSITY_CONTROL_STEPS) until the fluid particles in the control
        region cover it at one particle per l0^2.  A closed box needs none.
        """
        region = self.boundary.control_region()
        if region is None:
            return
        lo, hi = region
        sc = self.scene
        xf = self.x[self.fluid_rows]
        inside = np.count_nonzero((xf >= lo) & (xf < hi))
        self.density_ratio = inside * sc.l0**2 / ((hi - lo) * sc.W)
        self.n_target *= 1.0 + (1.0 - self.density_ratio) / DENSITY_CONTROL_STEPS

    def _health_fields(self):
        """The fluid particles' x, y, u, v, the pressure and n*/n0, as health reads them."""
        rows, sc = self.fluid_rows, self.scene
        return (self.x[rows], self.y[rows], self.u[rows], self.v[rows], self.p,
                self.n_star[rows] / sc.n0)

    def _check_health(self):
        self._check(health.detect(*self._health_fields(), self.scene.W,
                                  self.scene.reference_velocity))

    def _check(self, found, within_step=False):
        """Stop with SimulationDiverged if a health test failed (found: its message and
        kind, or None), naming the step that failed (the one under way if within_step).
        The report says where the fastest particle is and what the last pressure solve
        and number density looked like."""
        if found is None:
            return
        sc = self.scene
        message, kind = found
        report = health.report(*self._health_fields(), sc.W, sc.L, sc.l0, sc.periodic,
                               self.last_pressure_iterations)
        step, t = ((self.step_count + 1, self.t + self.dt) if within_step
                   else (self.step_count, self.t))
        raise health.SimulationDiverged(message, step, t, kind, report)
