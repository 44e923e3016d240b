"""Particle kinds shared by scenes and solver."""
FLUID = 0    # moves; velocity and pressure computed
WALL = 1     # fixed; takes part in the pressure equation, mirrored velocity in viscosity
DUMMY = 2    # fixed; number density and mirrored velocity only
INFLOW = 3   # inlet buffer: moves at the prescribed velocity, pressure unknown like a wall
OUTFLOW = 4  # outlet buffer: keeps the velocity it had at x = L, p = 0 (Dirichlet)
