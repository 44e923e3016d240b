"""A sequence of nearby sparse systems, as a Picard iteration makes them.

Each iteration of the grid references changes the matrix a little (the convecting
velocity, and in two fluids the viscosity by the interface), while its LU factorisation
costs most of the solve.  So a system is solved by GMRES preconditioned with the LU of an
earlier matrix of the sequence, and the matrix is factorised afresh only where that
preconditioner no longer reaches, within GMRES_ITERATIONS, ACCEPT times the true relative
residual ||b - A x|| / ||b|| that the direct solve of the factorised matrix reached
(about 1e-10 on the references' scaled matrices, whose rows range over rows^2).  Measured
against direct solves of every system (problem 3): the interface agrees to 1e-11 W / W at
80 rows and 7e-11 at 160, the velocity to 2e-10 of its maximum; with the assembly
vectorised as well, its reference on 20/40/80 rows took 22-29 s against 61-74 s (three
runs each), and the 160-row grid 190 s against 536 s (4 factorisations in 15 iterations).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse.linalg as spla

RESIDUAL_FLOOR = 1e-13  # the least relative residual GMRES is asked for
GMRES_ITERATIONS = 20  # beyond this the old factorisation is not worth keeping
ACCEPT = 10.0  # a GMRES answer may leave this many times the direct residual


class NearbySystems:
    """solve(A, b) for a sequence of matrices A that change little from one to the next."""

    def __init__(self):
        self._lu = None
        self._residual = RESIDUAL_FLOOR  # what the last direct solve reached
        self.factorisations = 0
        self.gmres_iterations = 0

    def _factorise(self, A):
        self._lu = spla.splu(A.tocsc())
        self.factorisations += 1

    def solve(self, A, b, x0=None):
        A = A.tocsr()
        norm_b = float(np.linalg.norm(b)) or 1.0
        if self._lu is not None:
            # right-preconditioned, so that GMRES minimises the true residual: A M z = r0
            # for the correction M z of x0, M the old factorisation's solve
            x0 = np.zeros_like(b) if x0 is None else x0
            r0 = b - A @ x0
            AM = spla.LinearOperator(A.shape, lambda z: A @ self._lu.solve(z))
            counter = []
            z, _ = spla.gmres(AM, r0, rtol=0.0, atol=0.1 * self._residual * norm_b,
                              restart=GMRES_ITERATIONS, maxiter=1,
                              callback=counter.append, callback_type="pr_norm")
            self.gmres_iterations += len(counter)
            x = x0 + self._lu.solve(z)
            if np.linalg.norm(b - A @ x) <= ACCEPT * self._residual * norm_b:
                return x
        self._factorise(A)
        x = self._lu.solve(b)
        self._residual = max(RESIDUAL_FLOOR, float(np.linalg.norm(b - A @ x)) / norm_b)
        return x
