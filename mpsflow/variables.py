"""The one registry of what mpsflow writes: every variable's units, long name and, for a
time average, its cell_methods.  Run files, gathered studies, references, stability and
speed-accuracy datasets all take their CF attributes from here."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Var:
    units: str
    long_name: str
    cell_methods: str = ""
    dims: tuple = ()  # in a run file (gathered datasets add the study's parameter)


_MEAN = "time: mean"
VARIABLES = {
    # coordinates
    "x": Var("m", "streamwise position of the bin centre", dims=('x',)),
    "y": Var("m", "cross-stream position of the bin centre", dims=('y',)),
    "station": Var("m", "streamwise position of the velocity station centre", dims=('station',)),
    "sample": Var("1", "index of the averaging interval"),
    "time": Var("s", "simulated time at the end of the averaging window"),
    "steady_sample": Var("1", "index of the steady-state test"),
    # one run
    "station_width": Var("m", "streamwise width of the velocity station", dims=('station',)),
    "interface_height": Var("m", "height of the liquid-liquid interface above the lower "
                                 "plate", _MEAN, dims=('x',)),
    "velocity_x": Var("m s-1", "mean streamwise velocity of the fluid particles in the bin",
                      _MEAN, dims=('station', 'y')),
    "velocity_x_exact": Var("m s-1", "exact fully developed two-layer streamwise velocity", dims=('y',)),
    "y_sample_mean": Var("m", "mean height of the fluid particles sampled in the velocity "
                              "bin", _MEAN, dims=('station', 'y')),
    "velocity_x_exact_at_samples": Var("m s-1", "exact fully developed two-layer streamwise "
                                                "velocity at the mean height of the sampled "
                                                "particles", dims=('station', 'y')),
    "steady_time": Var("s", "simulated time of the steady-state test", dims=('steady_sample',)),
    "steady_change": Var("1", "relative change of the monitored profiles over the window", dims=('steady_sample',)),
    "sample_time": Var("s", "end of the averaging interval", dims=('sample',)),
    **{f"{way}flow_rate_{ph}": Var("m2 s-1", f"phase-{ph} flow rate through the {plane} "
                                             "plane per unit depth (particles through it "
                                             "over the interval, those about to cross in "
                                             "part)", _MEAN, dims=("sample",))
       for way, plane in (("in", "inlet"), ("out", "outlet")) for ph in (1, 2)},
    "n_fluid": Var("1", "fluid particles present", dims=('sample',)),
    "n_inflow": Var("1", "inlet-buffer particles present", dims=('sample',)),
    "n_outflow": Var("1", "outlet-buffer particles present", dims=('sample',)),
    "particles_created": Var("1", "inlet-buffer particles created since the start", dims=('sample',)),
    "particles_removed": Var("1", "fluid particles removed at the outlet since the start", dims=('sample',)),
    "interior_surface_particles": Var("1", "most particles marked free-surface inside the "
                                           "channel in one step of the interval", dims=('sample',)),
    "centreline_velocity": Var("m s-1", "mean streamwise velocity within l0 of the "
                                        "centreline", _MEAN, dims=('x',)),
    "centreline_band": Var("m", "height of the centre of a sub-bin of the centreline band",
                           dims=('centreline_band',)),
    "centreline_band_share": Var("1", "share of the centreline band's particle samples in "
                                      "the sub-bin", _MEAN, dims=('x', 'centreline_band')),
    "centreline_band_height": Var("m", "mean height of the centreline band's particle "
                                       "samples in the sub-bin", _MEAN,
                                  dims=('x', 'centreline_band')),
    "centreline_velocity_exact": Var("m s-1", "exact fully developed velocity read at the "
                                              "centreline band's samples", dims=('x',)),
    "particle_density_1": Var("1", "phase-1 fluid particles per l0^2", _MEAN, dims=('x',)),
    "particle_density_2": Var("1", "phase-2 fluid particles per l0^2", _MEAN, dims=('x',)),
    "number_density_ratio": Var("1", "mean particle number density n*/n0 of the fluid, "
                                     "Eq. (2.4)", _MEAN, dims=('x',)),
    "interface_height_interval": Var("m", "height of the liquid-liquid interface above the "
                                          "lower plate over the averaging interval", _MEAN,
                                     dims=('sample', 'x')),
    "interface_samples_interval": Var("1", "fluid particle samples in the bin over the "
                                           "averaging interval (the weight of its interface "
                                           "height in a longer mean)", dims=('sample', 'x')),
    # scalars of a run (attributes of its file; variables along a study's parameter)
    "n_fluid_particles": Var("1", "fluid particles in the channel at the end of the run"),
    "particle_rows": Var("1", "particle rows across the channel, W / l0"),
    "l0": Var("m", "particle spacing"),
    "n_steps": Var("1", "time steps to the end of the run"),
    "t_final": Var("s", "simulated time at the end of the run"),
    "wall_time_s": Var("s", "solver wall time without kernel compilation"),
    "job_wall_time_s": Var("s", "whole-job wall time (Snakemake benchmark)"),
    "steady": Var("1", "1 if the steady-state test passed"),
    "particle_steps_per_second": Var("s-1", "solver throughput"),
    "velocity_rmsep": Var("1", "developed velocity RMS error over the exact maximum"),
    "interface_error": Var("1", "developed interface error in units of W"),
    "interface_height_developed": Var("m", "developed interface height, last W of the "
                                           "channel"),
    "interface_height_exact": Var("m", "exact developed interface height"),
    "entrance_length": Var("m", "where the centreline velocity comes within 1 % of the "
                                "developed"),
    "flow_balance_error": Var("1", "relative difference of outflow and inflow rates"),
    "interface_flatness": Var("1", "max - min of the interface over 1 W <= x <= L in "
                                   "0.05 W bins, in W"),
    "interface_flatness_long_mean": Var("1", "max - min over 1 W <= x <= L, in 0.05 W bins "
                                             "and in W, of the interface averaged from "
                                             "interface_long_mean_from to the end of the run"),
    "interface_long_mean_from": Var("s", "start of the long mean of the interface: when the "
                                         "analysed state is the run's own (its minimum time "
                                         "without min_time), no later than one window "
                                         "before the end"),
    "entered_fraction_interface": Var("1", "share of the developed interface band that "
                                           "entered through the inlet during the run"),
    # against a grid reference (gathered studies)
    "interface_height_reference": Var("m", "interface streamline of the steady grid "
                                           "Navier-Stokes reference"),
    "velocity_x_reference": Var("m s-1", "streamwise velocity of the grid reference, "
                                         "averaged over the station's span"),
    "velocity_deviation_reference": Var("1", "rms of (u_MPS - u_reference) over the "
                                             "station's bins, over the exact developed "
                                             "maximum"),
    "interface_deviation_reference": Var("1", "max |h_MPS - h_reference| / W in 0.05 W bins "
                                              "from 0.1 W to the end of the reference "
                                              "domain"),
    "interface_deviation_reference_l0_bins": Var("1", "max |h_MPS - h_reference| / W in "
                                                      "single interface bins"),
    "reference_uncertainty": Var("1", "max change of the reference interface between its "
                                      "two finest grids from 0.1 W on, in W"),
    "interface_flatness_reference": Var("1", "max - min of the reference's interface over "
                                             "1 W <= x <= its end in 0.05 W bins, in W"),
    "slowest_mode_decay_rate": Var("1", "Im k W of the slowest downstream mode of the "
                                        "developed flow, exp(i k x) (reference.modes)"),
    "slowest_mode_wavenumber": Var("1", "Re k W of that mode (0: it decays monotonically)"),
    "entrance_length_reference": Var("m", "where the reference's centreline velocity "
                                          "comes within 1 % of the developed"),
    # stability maps and the speed-accuracy study
    "outcome": Var("1", "stability class of the run"),
    "divergence_cause": Var("1", "what the solver detected when the run diverged"),
    "steps_run": Var("1", "steps run (diverged: the step it was detected)"),
    "run_velocity_rmsep": Var("1", "velocity RMS error over the exact maximum at the last "
                                   "step"),
    "run_wall_time_s": Var("s", "solver wall time of the run"),
    "courant": Var("1", "Courant number u_max dt / l0"),
    "diffusion_number": Var("1", "diffusion number nu_max dt / l0^2"),
    "mu_ratio": Var("1", "viscosity ratio mu1 / mu2"),
    "explicit_limit": Var("1", "largest stable diffusion number nu_max dt / l0^2 of "
                          "explicit viscosity, walls included"),
    "viscosity": Var("1", "viscosity time integration (implicit or explicit)"),
    "channel_inlet_velocity": Var("m s-1", "plug inlet velocity of the channel map"),
    "channel_courant": Var("1", "Courant number u_max dt / l0 of the channel map"),
    "channel_reynolds": Var("1", "Reynolds number U W / nu of the channel map"),
    "method": Var("1", "method choice (see method_settings)"),
    "w_over_l0": Var("1", "particle rows across W"),
    "diverged": Var("1", "outcome of the run"),
    # a reference's own file
    "interface_height_by_grid": Var("m", "interface streamline height on each grid"),
    "velocity_x_reference_field": Var("m s-1", "streamwise velocity, finest grid"),
    "grid_seconds": Var("s", "wall time of the steady solve on each grid"),
    "grid_rows": Var("1", "grid cells across W"),
}


def dims(name: str) -> tuple:
    return VARIABLES[name].dims


def cf(name: str, time_mean: bool = False) -> dict:
    """The CF attributes of a registered variable; with time_mean (a file whose fields
    are time averages and that has the scalar coordinate `time`) its cell_methods."""
    var = VARIABLES[name]
    out = {"units": var.units, "long_name": var.long_name}
    if time_mean and var.cell_methods:
        out["cell_methods"] = var.cell_methods
    return out
