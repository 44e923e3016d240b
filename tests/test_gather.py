"""Gathering runs into a study's dataset: what the figures are drawn from."""
import numpy as np
import xarray as xr

from mpsflow.studies.gather import gather

W = 1.0e-4


def _run_file(path, offset_in_bins):
    """A run whose bin means are the parabola u = 4 y (W - y) / W^2 taken at its
    samples' mean heights, which lie offset_in_bins of a bin above the bin centres, as
    the particle rows next to the plates do."""
    bins = 20
    dy = W / bins
    y = (np.arange(bins) + 0.5) * dy
    heights = np.clip(y + offset_in_bins * dy, 0.0, W)
    exact = 4.0 * y * (W - y) / W**2
    ds = xr.Dataset(
        {"velocity_x": (("station", "y"), [4.0 * heights * (W - heights) / W**2]),
         "y_sample_mean": (("station", "y"), [heights]),
         "velocity_x_exact": (("y",), exact),
         "interface_height": (("x",), np.full(4, 0.5 * W)),
         "station": (("station",), [W])},
        coords={"y": y, "x": (np.arange(4) + 0.5) * W / 4})
    ds.attrs.update(config_W=W, config_L=W, L_actual=W, diverged=0, n_steps=1, threads=1,
                    history="")
    ds.to_netcdf(path)
    return path


def test_a_gathered_profile_is_placed_at_the_heights_its_samples_had(tmp_path):
    # read at the bin centres, these bin means would sit 0.4 bin (up to 0.08 of the
    # maximum) off the profile they sample; placed at their samples' heights, only the
    # linear interpolation's error of a parabola on 20 bins (1 / 400) is left
    ds = gather([_run_file(tmp_path / "run.nc", 0.4)], "particles", [1000], n_y=64)
    y = ds["y"].values
    profile = 4.0 * y * (W - y) / W**2
    assert np.abs(ds["velocity_x"].values[0, 0] - profile).max() < 0.01
