"""The interface read as waves: the two-layer flow's interface mode and the measurement of
a run's fluctuation (mpsflow/waves.py, `mpsflow waves`)."""
import numpy as np
import pytest
import xarray as xr

from mpsflow import cli
from mpsflow.exact import developed_solution
from mpsflow.reference.modes import interface_waves
from mpsflow.waves import describe_waves, fluctuation_along_x, wave_spectrum

W, U, L = 1e-4, 0.01, 5e-4


def _lower_flow_slope(h, mu_ratio):
    q = [developed_solution(1.0, mu_ratio, 1.0, h=a, mean_velocity=1.0).flow_rates[0]
         for a in (h - 1e-5, h + 1e-5)]
    return (q[1] - q[0]) / 2e-5


@pytest.mark.parametrize("h, mu_ratio", [(0.50025, 10.0), (0.3, 0.1)])
def test_the_interface_mode_runs_from_the_kinematic_wave_to_the_interface_velocity(h, mu_ratio):
    """Long waves travel at dQ1/dh of the developed flow (a raised interface carries more
    of the lower layer: lubrication), short ones at U(h)."""
    c_long, c_short = interface_waves(h, mu_ratio, 1.0, [0.01, 30.0])
    assert abs(c_long.real - _lower_flow_slope(h, mu_ratio)) < 1e-4
    u_h = float(developed_solution(1.0, mu_ratio, 1.0, h=h, mean_velocity=1.0).velocity(h))
    assert abs(c_short.real - u_h) < 0.01 * u_h
    assert abs(c_long.real - u_h) > 0.2  # the two limits differ: the test separates them


def test_interface_waves_are_neutral_in_creeping_flow_and_not_with_inertia():
    """Without surface tension or gravity nothing restores a displaced interface in Stokes
    flow: Im c = 0; inertia gives a small Im c, linear in Re (Yih 1967)."""
    k = [1.0, 5.0, 10.0]
    creeping = interface_waves(0.50025, 10.0, 1e-4, k)
    inertial = interface_waves(0.50025, 10.0, 1.0, k)
    assert np.all(np.abs(inertial.imag) > 5e-4)
    assert np.all(np.abs(creeping.imag) < 1e-3 * np.abs(inertial.imag))
    assert np.allclose(creeping.real, inertial.real, rtol=0.01)


def test_interface_waves_are_the_same_seen_from_either_plate():
    """Turning the channel over (h -> 1 - h, the layers' viscosities swapped, Re read
    with the other layer's viscosity) leaves a wave's speed and growth unchanged."""
    k = [2.0, 8.0]
    a = interface_waves(0.4, 4.0, 2.0, k)
    b = interface_waves(0.6, 0.25, 0.5, k)
    assert np.allclose(a, b, rtol=1e-6, atol=1e-9)


def test_equal_viscosities_leave_a_material_line():
    c = interface_waves(0.3633, 1.0, 1.0, [1.0, 10.0])
    assert np.allclose(c, 6 * 0.3633 * (1 - 0.3633), rtol=1e-9)


def _run(waves, noise=0.0, intervals=40, seed=0):
    """A channel run file's interface of each interval: a mean height plus the given
    travelling waves (amplitude / W, wavenumber per W, speed per U) and white noise."""
    l0 = W / 50
    x = np.arange(0.5 * l0, L, l0)
    dt = 0.05 * L / U
    t = dt * np.arange(1, intervals + 1)
    rng = np.random.default_rng(seed)
    xi, ti = x[None, :] / W, t[:, None] * U / W
    h = 0.5 + sum((a * np.sin(k * (xi - c * ti)) for a, k, c in waves), np.zeros((t.size, x.size)))
    h = W * (h + noise * rng.standard_normal(h.shape))
    ds = xr.Dataset({"interface_height_interval": (("sample", "x"), h),
                     "interface_samples_interval": (("sample", "x"), np.full(h.shape, 100.0)),
                     "sample_time": ("sample", t)}, coords={"x": x})
    # the mean velocity is the inlet's flow over W: the key u_mean (here a decoy) is
    # read only with q_ratio
    ds.attrs.update(config_W=W, config_u_mean=2 * U, flow_rate_1_exact=0.3 * U * W,
                    flow_rate_2_exact=0.7 * U * W, L_actual=L, interface_long_mean_from=0.0,
                    config_rho1=1000.0, config_rho2=1000.0, config_mu1=1e-2, config_mu2=1e-3,
                    interface_height_exact=0.50025 * W)
    return ds


def test_a_travelling_wave_is_read_at_its_speed_and_noise_as_noise():
    k = 2 * np.pi / 0.625  # four wavelengths in the 2-4.5 W span
    s = wave_spectrum(_run([(0.002, k, 0.97)], noise=0.0002), (2.0, 4.5))
    i = int(np.argmax(s["power_share"]))
    assert abs(s["wavenumber"][i] - k) < 0.01 * k
    assert s["power_share"][i] > 0.5
    assert abs(s["speed"][i] - 0.97) < 0.01
    assert s["coherence"][i] > 0.99
    noise = wave_spectrum(_run([], noise=0.002), (2.0, 4.5))
    assert np.median(noise["coherence"]) < 0.3


def test_the_fluctuation_along_x_shows_where_waves_grow():
    ds = _run([(0.002, 2 * np.pi / 0.625, 1.0)])
    ds["interface_height_interval"] = (0.5 * W + (ds["interface_height_interval"] - 0.5 * W)
                                       * ds["x"] / L)  # amplitude rising along x
    edges, rms = fluctuation_along_x(ds)
    assert edges[0] == 0.0 and edges[-1] == pytest.approx(L / W)
    assert np.all(np.diff(rms) > 0)


def test_waves_command_prints_the_mode_beside_the_measurement(tmp_path, capsys):
    path = tmp_path / "run.nc"
    _run([(0.002, 2 * np.pi / 0.625, 1.0)], noise=0.0002).to_netcdf(path)
    assert cli.main(["waves", str(path), "--span", "2", "4.5"]) == 0
    out = capsys.readouterr().out
    assert "mode speed (U)" in out and "rms fluctuation along x" in out
    assert describe_waves(xr.load_dataset(path)).count("\n") > 10
    short = _run([], intervals=2)
    short.to_netcdf(tmp_path / "short.nc")
    assert cli.main(["waves", str(tmp_path / "short.nc")]) == 2
    assert "at least 3 are needed" in capsys.readouterr().err
    periodic = xr.Dataset(attrs={"config_W": W})
    periodic.to_netcdf(tmp_path / "periodic.nc")
    assert cli.main(["waves", str(tmp_path / "periodic.nc")]) == 2
    assert "channel run file" in capsys.readouterr().err


def _collocated_speeds(h, mu_ratio, reynolds, k, n=16):
    """Every phase speed of the travelling problem written afresh as a generalised
    eigenproblem A z = c B z in phi of both layers (Chebyshev collocation) and the
    interface displacement eta: an independent check of the shooting determinant.  n = 16
    a layer: the fourth derivative's rounding grows as n^8 (1e-5 off at 48)."""
    import scipy.linalg as sla

    from mpsflow.reference.modes import _base, _chebyshev

    mu, U, dU, d2U = _base(h, mu_ratio, reynolds)
    m = n + 1
    size = 2 * m + 1  # phi of each layer, then eta
    A = np.zeros((size, size), complex)
    B = np.zeros((size, size), complex)
    ops = []
    for j, (lo, hi) in enumerate(((0.0, h), (h, 1.0))):
        y, D = _chebyshev(n, lo, hi)
        D2 = D @ D
        I = np.eye(m)
        s = slice(j * m, (j + 1) * m)
        lap = D2 - k * k * I
        # i k [(U - c) lap phi - U'' phi] = nu lap^2 phi
        A[s, s] = mu[j] * lap @ lap - 1j * k * (np.diag(U(y, j)) @ lap - np.diag(d2U(y, j)))
        B[s, s] = -1j * k * lap
        ops.append((np.arange(size)[s], D, D2, D2 @ D))
    (i1, D1, D1_2, D1_3), (i2, D2_, D2_2, D2_3) = ops
    eta = 2 * m
    rows = (i1[0], i1[1], i1[-1], i1[-2], i2[0], i2[1], i2[-1], i2[-2])
    A[rows, :] = 0.0
    B[rows, :] = 0.0
    A[i1[0], i1[0]] = 1.0  # no slip at the plates
    A[i1[1], i1] = D1[0]
    A[i2[-1], i2[-1]] = 1.0
    A[i2[-2], i2] = D2_[-1]
    A[i1[-1], i1[-1]], A[i1[-1], i2[0]] = 1.0, -1.0  # v continuous
    A[i1[-2], i1] = D1[-1]  # [phi'] = -eta [U']
    A[i1[-2], i2] -= D2_[0]
    A[i1[-2], eta] = -(dU(h, 1) - dU(h, 0))
    A[i2[0], i1] = mu[0] * (D1_2[-1] + k * k * np.eye(m)[-1])  # tangential stress
    A[i2[0], i2] -= mu[1] * (D2_2[0] + k * k * np.eye(m)[0])
    for sign, idx, d1, d3, at, j in ((1.0, i1, D1[-1], D1_3[-1], i1[-1], 0),
                                     (-1.0, i2, D2_[0], D2_3[0], i2[0], 1)):  # normal
        A[i2[1], idx] += sign * (mu[j] * (d3 - 3 * k * k * d1) - 1j * k * U(h, j) * d1)
        A[i2[1], at] += sign * 1j * k * dU(h, j)
        B[i2[1], idx] -= sign * 1j * k * d1
    A[eta, i1[-1]], A[eta, eta], B[eta, eta] = 1.0, U(h, 0), 1.0  # phi(h) = -(U(h) - c) eta
    c = sla.eig(A, B, right=False)
    return c[np.isfinite(c)]


@pytest.mark.parametrize("h, mu_ratio, reynolds",
                         [(0.50025, 10.0, 1.0), (0.3, 0.1, 5.0), (0.7185, 100.0, 1.0)])
def test_the_interface_mode_is_an_eigenvalue_of_the_collocated_problem(h, mu_ratio, reynolds):
    for k, c in zip((1.0, 5.0), interface_waves(h, mu_ratio, reynolds, [1.0, 5.0])):
        collocated = _collocated_speeds(h, mu_ratio, reynolds, k)
        nearest = collocated[np.argmin(np.abs(collocated - c))]
        assert abs(nearest - c) < 1e-6 * abs(c)
        assert abs(nearest.imag - c.imag) < 1e-3 * abs(c.imag)  # the growth too


def test_coherence_stays_within_one_over_few_intervals():
    """A wave carried on unchanged whose amplitude swells and ebbs over four intervals:
    normalised by the power of all four, its coherence read 1.05."""
    ds = _run([(0.002, 2 * np.pi / 0.625, 1.0)], intervals=4)
    swell = xr.DataArray([1.0, 2.0, 2.0, 1.0], dims="sample")
    ds["interface_height_interval"] = 0.5 * W + (ds["interface_height_interval"] - 0.5 * W) * swell
    s = wave_spectrum(ds, (2.0, 4.5))
    i = int(np.argmax(s["power_share"]))
    assert 0.8 < s["coherence"][i] <= 1.0 + 1e-12
