"""Converged grid references of the developing channel (steady Navier-Stokes)."""

# The references hold from here on: the inlet corners, where the plug meets the walls,
# are singular, so a run is compared with its reference, and a reference's own grid
# convergence is measured, from this x.
COMPARE_FROM_OVER_W = 0.1
