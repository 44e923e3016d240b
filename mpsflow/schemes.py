"""Named discretisation schemes: which form of each MPS operator a run uses.

A scheme is chosen by name (configuration key `scheme`); each name stands for one fixed
set of choices, listed here and nowhere else.

consistent (default)
    Operators normalised on each particle's own neighbourhood, so that they are exact for
    linear fields (gradient, divergence) and for |r|^2 (Laplacian) on any arrangement;
    the wall no-slip on the end-of-step velocity; Fickian particle shifting; the mixed
    pressure source with its density term read from a smooth-kernel particle
    concentration, at one rate in time below the default step; BDF2 for the implicit
    viscous step; the mean pressure force in the prediction (incremental projection,
    pressure_force.py); where the viscosities differ, the Newtonian stress
    div(mu (grad u + grad u^T)) instead of the Laplacian form
    (viscosity.stress_operator).  docs/design.md gives the measurements behind each
    choice.
paper
    The paper's operators (Eqs. 2.4-2.11: the lattice constants n0 and lambda in every
    normalisation), with the mixed source of Tanaka & Masunaga (2010) on the number
    density, first-order (backward Euler) viscosity, no shifting.
paper_pnd
    As `paper`, with the paper's own source term, Eq. (2.16): the number-density
    deviation alone.  It diverges in the channel (kept to show where and why).
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Scheme:
    name: str
    corrected_gradient: bool  # pressure gradient and divergence by the moment matrix
    local_laplacian: bool  # viscous Laplacian normalised by each particle's sum w r^2
    wall_slip_correction: bool  # streamwise no-slip on the velocity after the pressure
    shifting: bool  # Fickian particle shifting (shifting.py)
    source: str  # "mixed" (divergence + density term) or "pnd" (Eq. 2.16)
    density_measure: str  # "concentration" (Wendland kernel) or "number_density" (2.4)
    density_weight: float  # weight gamma of the density term in the mixed source ...
    density_weight_courant: float  # ... at steps of this Courant number and larger
    # (density_term_weight; 0: at every step)
    bdf2: bool  # second-order (BDF2) implicit viscosity instead of backward Euler
    incremental_pressure: bool  # the prediction carries the mean pressure force
    newtonian_stress: bool  # unequal viscosities: div(mu (grad u + grad u^T)), u-v coupled

    def density_term_weight(self, dt: float, l0: float, velocity: float) -> float:
        """gamma of the mixed source (pressure.mixed_source) for a step dt: density_weight
        at steps of Courant number velocity dt / l0 >= density_weight_courant, and
        density_weight dt / dt_w below that step dt_w.

        The density term removes a fraction gamma of the density error each step, and
        its kick is gamma dn / (n0 dt) in velocity: a fixed gamma relaxes the error at a
        rate gamma / dt, and the particle-scale noise of the density puts a velocity
        noise into the flow that grows as 1 / dt.  Below the default step that noise
        outweighed what the smaller step gains (the developed flow of problem 1 and the
        explicit viscosity's runs, docs/design.md section 2), so there the weight falls
        with the step and the rate stays the default step's; the stations next to the
        inlet lose by it at small steps (same section).  Larger steps keep the weight:
        a larger one gained them nothing."""
        if self.density_weight_courant <= 0.0:
            return self.density_weight
        dt_w = self.density_weight_courant * l0 / velocity  # as timescales.time_step
        return self.density_weight * min(1.0, dt / dt_w)

    def takes_stress(self, mu1: float, mu2: float) -> bool:
        """Whether the viscous step takes the Newtonian stress (u and v coupled): only
        where the viscosities differ, since with one viscosity it is the Laplacian."""
        return self.newtonian_stress and mu1 != mu2


SCHEMES = {
    "consistent": Scheme("consistent", corrected_gradient=True, local_laplacian=True,
                         wall_slip_correction=True, shifting=True, source="mixed",
                         density_measure="concentration", density_weight=0.05,
                         density_weight_courant=0.2, bdf2=True,
                         incremental_pressure=True, newtonian_stress=True),
    "paper": Scheme("paper", corrected_gradient=False, local_laplacian=False,
                    wall_slip_correction=False, shifting=False, source="mixed",
                    density_measure="number_density", density_weight=0.01,
                    density_weight_courant=0.0, bdf2=False,
                    incremental_pressure=False, newtonian_stress=False),
    "paper_pnd": Scheme("paper_pnd", corrected_gradient=False, local_laplacian=False,
                        wall_slip_correction=False, shifting=False, source="pnd",
                        density_measure="number_density", density_weight=1.0,
                        density_weight_courant=0.0, bdf2=False,
                        incremental_pressure=False, newtonian_stress=False),
}
