"""Grid Navier-Stokes reference of the developing channel: limits, convergence, domain."""
import numpy as np
import pytest

from mpsflow.config import validate
from mpsflow.exact import developed_solution
from mpsflow.reference.dataset import reference_dataset
from mpsflow.reference.stream_function import solve_channel, streamline_height

W, NU = 1e-4, 1e-6


def test_develops_to_the_exact_two_layer_solution():
    sol = solve_channel(W, 3 * W, 0.3, 0.01, 0.01, NU, 40)
    h = streamline_height(sol)
    exact = developed_solution(W, 1e-3, 1e-3, q_ratio=3 / 7, mean_velocity=0.01)
    assert h[-1] / W == pytest.approx(exact.interface_height / W, abs=3e-4)  # 0.36326
    u_out = np.gradient(sol.psi[-1], sol.y)
    assert u_out.max() == pytest.approx(0.015, rel=2e-3)  # Poiseuille: 1.5 U
    assert h[0] / W == pytest.approx(0.3, abs=1e-12)  # leaves the inlet at h1_in


def test_second_order_convergence_and_symmetry():
    heights = []
    for rows in (20, 40, 80):  # (10, 20, 40) is not yet asymptotic: 1.55
        heights.append(streamline_height(solve_channel(W, 2 * W, 0.3, 0.01, 0.01, NU, rows)))
    on_fine = [np.interp(np.linspace(0, 2 * W, heights[-1].size),
                         np.linspace(0, 2 * W, h.size), h) for h in heights]
    e1 = np.abs(on_fine[0] - on_fine[1]).max()
    e2 = np.abs(on_fine[1] - on_fine[2]).max()
    assert 1.7 < np.log2(e1 / e2) < 2.4
    # Q1 = Q2 at h1_in = 0.3 and 0.7 are mirror images of each other
    low = streamline_height(solve_channel(W, 2 * W, 0.3, 0.5 / 0.3 * 0.01, 0.5 / 0.7 * 0.01,
                                          NU, 20))
    high = streamline_height(solve_channel(W, 2 * W, 0.7, 0.5 / 0.7 * 0.01, 0.5 / 0.3 * 0.01,
                                           NU, 20))
    np.testing.assert_allclose(low + high, W, atol=1e-9 * W)


def test_short_domain_equals_long_one_in_the_developing_region():
    short = solve_channel(W, 2 * W, 0.3, 0.01, 0.01, NU, 20)
    long = solve_channel(W, 5 * W, 0.3, 0.01, 0.01, NU, 20)
    hs, hl = streamline_height(short), streamline_height(long)
    assert np.abs(hs - hl[: hs.size]).max() < 1e-4 * W


def test_reference_dataset_records_convergence():
    cfg = validate({"scene": "channel", "w_over_l0": 20, "h1_inlet": 0.3,
                    "u1_inlet": 0.01, "u2_inlet": 0.01})
    ds = reference_dataset(cfg, rows=(20, 40, 80))
    assert ds.attrs["h1_inlet_actual"] == pytest.approx(0.3)
    assert np.size(ds.attrs["observed_order"]) == 1 and ds.attrs["observed_order"][0] > 1.7
    # the uncertainty is read where runs are compared (x >= 0.1 W), not at the corner
    x, by_grid = ds["x"].values, ds["interface_height_by_grid"].values
    finest_change = np.abs(by_grid[-1] - by_grid[-2])
    assert ds.attrs["interface_uncertainty_over_W"] == pytest.approx(
        finest_change[x >= 0.1 * ds.attrs["config_W"]].max() / ds.attrs["config_W"])
    assert ds.attrs["interface_uncertainty_over_W"] < ds.attrs["interface_change_max_over_W"][-1]
    assert ds["interface_height"].attrs["units"] == "m"
    with pytest.raises(ValueError, match="rho1 = rho2"):
        reference_dataset(validate({**cfg, "rho1": 900.0}))
    two = reference_dataset(validate({**cfg, "mu1": 1e-2}), rows=(10, 20))
    assert "MAC" in two.attrs["reference_method"]
    assert np.isfinite(two["interface_height"].values).all()


def test_interface_deviation_pairs_each_bin_with_the_reference_over_it():
    """A run whose interface is the reference's, sampled in l0 bins whose centres sit off
    the 0.05 W bins' centres on a steep slope (0.5 per W, as behind problem 2's inlet),
    reads no deviation; a run 0.004 W low reads 0.004 W.  Comparing the runs' bin means
    with the reference's mean over each whole 0.05 W bin read the offset times the slope
    (0.0022 W for the first run)."""
    import xarray as xr

    from mpsflow.comparison import interface_deviation

    W = 1.0
    rx = np.linspace(0.0, 2.0, 2001)
    rh = 0.3 + 0.2 * np.tanh(2.5 * rx)  # slope 0.5 at the inlet
    reference = xr.Dataset({"interface_height": ("x", rh)}, coords={"x": rx})
    x = (np.arange(100) + 0.5) * 0.02  # l0 = 0.02 W: bins [0.1, 0.15) hold 0.11 and 0.13
    exact = np.array([np.interp(np.linspace(a - 0.01, a + 0.01, 201), rx, rh).mean()
                      for a in x])
    for offset in (0.0, -0.004):
        run = xr.Dataset({"interface_height": ("x", exact + offset)}, coords={"x": x},
                         attrs={"config_W": W})
        assert interface_deviation(run, reference) == pytest.approx(abs(offset), abs=2e-5)
        assert interface_deviation(run, reference, bin_over_W=0) == pytest.approx(
            abs(offset), abs=2e-5)


def band_run(x, heights, shares, centre, exact):
    """A run file's centreline fields: its band samples at `heights` (x, sub-bin) with
    `shares`, its centreline velocity and the exact developed one read at the samples."""
    import xarray as xr

    heights = np.asarray(heights, float)
    return xr.Dataset(
        {"centreline_band_height": (("x", "centreline_band"), heights),
         "centreline_band_share": (("x", "centreline_band"), np.asarray(shares, float)),
         "centreline_velocity": (("x",), np.asarray(centre, float)),
         "centreline_velocity_exact": (("x",), np.asarray(exact, float))},
        coords={"x": x})


def test_entrance_length_reads_a_centreline_that_decelerates():
    """The centreline accelerates from the plug in one fluid but decelerates where a more
    viscous layer sits on it (mu1/mu2 = 100: 1.08 to 0.76 cm/s).  Both read where it comes
    within 1 % of the developed value; reaching 99 % alone read the first bin for the
    decelerating one.  The reference's centreline takes the same reading."""
    import xarray as xr

    from mpsflow.comparison import reference_entrance_length
    from mpsflow.diagnostics import entrance_length

    x = np.linspace(0.0, 3.0, 301)
    for start, end in ((1.0, 1.5), (1.08, 0.76)):
        centre = end + (start - end) * np.exp(-x / 0.3)  # within 1 % at 0.3 ln(100 d / end)
        expected = 0.3 * np.log(100 * abs(start - end) / end)
        centre[:3] = np.nan  # empty bins at the inlet read nothing
        assert entrance_length(x, centre, end) == pytest.approx(expected, abs=0.011)
        y = np.linspace(0.0, 1.0, 21)
        field = np.repeat(centre[3:, None], y.size, axis=1)
        reference = xr.Dataset({"velocity_x": (("x", "y"), field)},
                               coords={"x": x[3:], "y": y})
        run = band_run(x, np.full((x.size, 1), 0.5), np.ones((x.size, 1)), centre,
                       np.full(x.size, end))
        measured = reference_entrance_length(reference, run)
        assert measured == pytest.approx(expected, abs=0.011)
    assert np.isnan(entrance_length(x, np.full_like(x, 1.2), 1.5))


def test_the_centreline_reading_does_not_depend_on_where_its_samples_sit():
    """Where the profile is steep across the centreline band (the unequal-inlet case: 5 %
    of the developed value over 0.02 W), the band's particle mean depends on where its
    samples sit.  A run whose flow is the reference's exactly, its samples off the band's
    centre by up to a fifth of its half width, reads the reference's entrance length
    when the exact and reference profiles are read at its samples; normalised by the
    profile's even mean over the band, it read a different one."""
    import xarray as xr

    from mpsflow.comparison import reference_entrance_length
    from mpsflow.diagnostics import band_reading, entrance_length

    x = np.linspace(0.0, 3.0, 301)
    ramp = 1.0 - 0.2 * np.exp(-x / 0.3)  # 99 % of developed at 0.3 ln 20
    y = np.linspace(0.0, 1.0, 101)

    def profile(yy):  # developed, steep across the band 0.48 - 0.52
        return 1.0 - 2.5 * (yy - 0.5)

    field = ramp[:, None] * profile(y)[None, :]
    reference = xr.Dataset({"velocity_x": (("x", "y"), field)}, coords={"x": x, "y": y})
    # two sub-bins; the samples drift from below the centre to above it along x
    offset = 0.004 * np.cos(2 * np.pi * x / 1.3)
    heights = np.column_stack([0.49 + offset, 0.51 + offset])
    shares = np.column_stack([0.6 + 0.3 * np.sin(x), 0.4 - 0.3 * np.sin(x)])
    exact = band_reading(shares, heights, profile)
    centre = ramp * exact  # the particle mean of a run that moves as the reference
    run = band_run(x, heights, shares, centre, exact)
    crossing = 0.3 * np.log(20.0)
    assert entrance_length(x, centre / exact, 1.0) == pytest.approx(crossing, abs=0.011)
    assert reference_entrance_length(reference, run) == pytest.approx(crossing, abs=0.011)
    even = profile(np.linspace(0.48, 0.52, 41)).mean()
    assert abs(entrance_length(x, centre / even, 1.0) - crossing) > 0.05


def test_a_two_fluid_column_is_read_on_each_side_of_its_kink():
    """Problem 3's developed profile (mu1/mu2 = 10) on cell centres: its slope jumps at
    the interface, and linear interpolation across the kink reads the centreline band
    (|y - W/2| < W/63, holding the interface) high: 0.44 % on 80 rows.  Read on each
    side of the interface it is exact to 1e-4 on 80 and 160 rows.  A reference dataset
    whose viscosities differ is read so; one whose viscosities are equal is not."""
    import xarray as xr

    from mpsflow.comparison import column_profile, reference_entrance_length

    ex = developed_solution(1.0, 10.0, 1.0, q_ratio=0.4185, mean_velocity=1.0)
    h = ex.interface_height
    band = np.linspace(0.5 - 1 / 63, 0.5 + 1 / 63, 41)
    exact = ex.velocity(band).mean()
    for n in (80, 160):
        yc = (np.arange(n) + 0.5) / n
        ry = np.concatenate([[0.0], yc, [1.0]])
        column = np.concatenate([[0.0], ex.velocity(yc), [0.0]])
        assert column_profile(ry, column, band, h).mean() == pytest.approx(exact, rel=1e-4)
        assert column_profile(ry, column, band).mean() > exact * (1 + 1e-3)
    x = np.linspace(0.0, 2.0, 201)
    ramp = 1.0 - 0.2 * np.exp(-x / 0.3)  # a centreline approaching the developed one
    field = ramp[:, None] * column[None, :]
    # a run whose band samples sit evenly over the band
    run = band_run(x, np.tile(band, (x.size, 1)), np.ones((x.size, band.size)),
                   ramp * exact, np.full(x.size, exact))
    for mu2, crossing in ((0.1, 0.3 * np.log(20.0)), (1.0, None)):
        reference = xr.Dataset(
            {"velocity_x": (("x", "y"), field),
             "interface_height": (("x",), np.full(x.size, h))},
            coords={"x": x, "y": ry}, attrs={"config_mu1": 1.0, "config_mu2": mu2})
        length = reference_entrance_length(reference, run)
        if crossing is not None:
            assert length == pytest.approx(crossing, abs=0.011)
        else:  # read across the kink: 0.1 % fast, it crosses earlier
            assert length < 0.3 * np.log(20.0) - 0.02


def test_interface_flatness_reads_0p05_W_bins_from_one_W_on():
    """max - min of the 0.05 W bin means over 1 W..x_to: what lies before 1 W (the
    developing region) or past x_to is not read, a step inside is; the run's figure and
    the reference's own (the context the summary shows beside it) share the function."""
    from mpsflow.diagnostics import interface_flatness

    x = np.linspace(0.0, 5.0 * W, 2001)
    h = np.full_like(x, 0.5 * W)
    h[x < 0.95 * W] = 0.6 * W  # still developing
    h[x > 4.0 * W] = 0.45 * W  # past x_to below
    h[(x > 2.0 * W) & (x < 2.5 * W)] += 0.004 * W
    h[::7] = np.nan  # empty samples are skipped
    assert interface_flatness(x, h, W, 4.0 * W) == pytest.approx(0.004, abs=1e-9)
    assert interface_flatness(x, h, W, 5.0 * W) == pytest.approx(0.054, abs=1e-9)
    assert np.isnan(interface_flatness(x, h, W, 1.02 * W))  # no whole bin


def _papkovich_fadle_roots():
    """The first even and odd roots of sin(2 l) +- 2 l = 0 (Stokes flow in a strip of
    half-width 1, psi ~ exp(-l x)), from Newton's method on the closed form."""
    roots = []
    for sign, guess in ((1.0, 2.1 + 1.1j), (-1.0, 3.7 + 1.4j)):
        lam = guess
        for _ in range(50):
            lam -= (np.sin(2 * lam) + sign * 2 * lam) / (2 * np.cos(2 * lam) + sign * 2)
        roots.append(lam)
    return roots


def test_spatial_modes_of_one_fluid_are_the_papkovich_fadle_roots():
    """Creeping one-fluid flow: the two slowest downstream modes are the strip's even and
    odd Papkovich-Fadle roots (per half-width l, so k = 2 (Im l + i Re l) per W),
    wherever the (passive) interface sits; inertia (Re = 1) slows the decay."""
    from mpsflow.reference.modes import downstream_modes

    even, odd = _papkovich_fadle_roots()
    k = downstream_modes(0.3, 1.0, 1e-6)
    assert k[0] == pytest.approx(2 * (even.imag + 1j * even.real), rel=1e-6)  # 2.25+4.21i
    assert k[1] == pytest.approx(2 * (odd.imag + 1j * odd.real), rel=1e-6)  # 2.77+7.50i
    assert 3.8 < downstream_modes(0.6, 1.0, 1.0, count=1)[0].imag < 4.0  # 3.8926


def test_spatial_modes_are_the_same_seen_from_either_plate():
    """Turning the channel upside down swaps the layers: (mu1/mu2, h, Re on mu2) and
    (mu2/mu1, 1 - h, Re mu2/mu1) are one flow, with the same eigenvalues."""
    from mpsflow.reference.modes import downstream_modes

    for ratio, h, reynolds in ((10.0, 0.5, 1.0), (10.0, 0.1, 0.01), (100.0, 0.1, 0.01)):
        a = downstream_modes(h, ratio, reynolds, count=1)
        b = downstream_modes(1 - h, 1 / ratio, reynolds / ratio, count=1)
        np.testing.assert_allclose(a, b, rtol=1e-6)


@pytest.mark.slow
def test_two_fluid_reference_decays_at_the_slowest_mode_rate():
    """Problem 3 (mu1 = 10 mu2): the slowest downstream mode is monotone, 3.16 / W, so
    the interface still sits about 0.01 W above its developed height at 1 W.  The
    sharp-interface reference approaches that height at this rate (40 rows: 3.21 / W over
    1-1.5 W, 160 rows 3.28 / W, the faster modes not yet gone)."""
    from mpsflow.exact import interface_height
    from mpsflow.reference.mac import solve
    from mpsflow.reference.modes import downstream_modes

    U, q, h_in = 0.01, 0.4185, 0.7
    u1, u2 = q / (1 + q) * U / h_in, U / (1 + q) / (1 - h_in)
    h_dev = interface_height(q, 10.0)
    slowest = downstream_modes(h_dev, 10.0, 1000.0 * U * W / 1e-3)[0]
    assert slowest.real == 0.0  # monotone
    assert slowest.imag == pytest.approx(3.16, abs=0.01)
    sol = solve(W, 3 * W, h_in, u1, u2, 1e-2, 1e-3, 1000.0, 40)
    x = sol.x_faces / W
    span = (x >= 1.0) & (x <= 1.5)
    rate = -np.polyfit(x[span], np.log(sol.interface[span] / W - h_dev), 1)[0]
    assert rate == pytest.approx(slowest.imag, rel=0.05)
    # one fluid at the same Re would have had it back at 3.89 / W, oscillating
    assert abs(rate - downstream_modes(h_dev, 1.0, 1.0)[0].imag) > 0.5


def test_nearby_systems_match_direct_solves_with_fewer_factorisations():
    """A Picard-like sequence of slowly changing sparse systems: each answer equals the
    direct solve's, and the old factorisation serves the small changes."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    from mpsflow.reference.lu import NearbySystems

    n = 400
    rng = np.random.default_rng(3)
    lap = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n)) * n**2
    convection = sp.diags([-1.0, 1.0], [-1, 1], shape=(n, n)) * n
    b = rng.normal(size=n)
    systems, x = NearbySystems(), None
    for k, strength in enumerate([1.0, 1.01, 1.02, 1.03, 50.0, 50.5]):
        A = (lap + strength * convection + sp.diags(rng.uniform(1, 2, n))).tocsr()
        x = systems.solve(A, b, x0=x)
        direct = spla.spsolve(A.tocsc(), b)
        assert np.abs(x - direct).max() <= 1e-9 * np.abs(direct).max(), k
    # the first system and the jump to strength 50 were factorised, the small steps not
    assert systems.factorisations == 2 and systems.gmres_iterations > 0
