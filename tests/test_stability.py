"""Stability study: classes of runs at the edges where the schemes fail."""
import numpy as np
import pytest

from mpsflow.studies.stability import boundaries, classify_point, combine, point_config, scan
from mpsflow.viscosity import explicit_limit

pytestmark = pytest.mark.slow  # simulations or subprocesses of seconds each


def test_point_config_sets_courant_and_diffusion_independently():
    cfg = point_config("implicit", 0.5, 100.0, 10.0, 20, 50)
    from mpsflow.api import make_run

    sim = make_run(cfg).sim
    l0 = sim.scene.l0
    assert sim.scene.reference_velocity * sim.dt / l0 == pytest.approx(0.5)
    assert cfg["mu1"] / cfg["rho1"] * sim.dt / l0**2 == pytest.approx(100.0)
    assert cfg["mu1"] / cfg["mu2"] == pytest.approx(10.0)


def test_explicit_diverges_above_its_limit_and_not_below():
    """The lattice analysis' limit (walls included) at the default kernel radius: both
    schemes run 2,000 steps at 0.95 of it and blow up at 1.3 times it within half that
    (measured: step 107 paper, 245 consistent; when depends on the round-off seed the
    pressure tolerance leaves, 95 and 110 at 1e-5; just above the limit, at 1.05, the
    growth is too slow to show in 2,000 steps)."""
    from mpsflow.config import validate

    limit = explicit_limit(2.0)  # the default kernel radius

    def point(factor, scheme):
        cfg = point_config("explicit", 0.2, factor * limit, 1.0, 20, 2000)
        return classify_point(validate({**cfg, "scheme": scheme}), 0.02)

    for scheme in ("paper", "consistent"):
        below, above = point(0.95, scheme), point(1.3, scheme)
        assert below["class"] == 0 and below["step"] == 2000, (scheme, below)
        assert above["class"] == 2 and above["cause"] > 0 and above["step"] < 1000, above


def test_explicit_limit_under_the_newtonian_stress():
    """mu1/mu2 = 10 takes the Newtonian stress, whose e e^T part lowers the explicit
    limit from 0.385 to 0.178 (re = 2 l0).  The consistent scheme runs 2,000 steps at
    0.95 of it and blows up at 1.3 times it (measured: step 140; at 1.1 it ran 2,000); the
    input check refuses 0.3, which the one-viscosity limit would pass."""
    from mpsflow.config import ConfigError, validate
    from mpsflow.limits import check_limits

    limit = explicit_limit(2.0, 0.1)
    assert 0.17 < limit < 0.185 and explicit_limit(2.0) > 0.38

    def point(diffusion):
        return validate({**point_config("explicit", 0.2, diffusion, 10.0, 20, 2000),
                         "scheme": "consistent"})

    below, above = (classify_point(point(f * limit), 0.02) for f in (0.95, 1.3))
    assert below["cause"] == 0 and below["step"] == 2000, below
    assert above["class"] == 2 and above["cause"] > 0 and above["step"] < 1000, above
    check_limits(point(0.95 * limit))
    with pytest.raises(ConfigError, match="Newtonian stress"):
        check_limits({**point(0.3), "dt": None, "diffusion_number": 0.3})


def test_implicit_stable_and_accurate_at_diffusion_number_1000():
    # at the study's resolution, W/l0 = 20 (measured RMSEP 0.007 and 0.011); at 16 the
    # interface bin of ratio 100 puts it at 0.020, the tolerance itself
    for ratio in (1.0, 100.0):
        out = classify_point(point_config("implicit", 0.2, 1000.0, ratio, 20, 200), 0.02)
        assert out["class"] == 0 and out["step"] == 200, (ratio, out)


def test_scan_dataset_and_boundaries():
    ds = combine([scan(s, [0.2], [0.3, 10.0], [1.0], 0.2, w_over_l0=12, max_steps=400)
                  for s in ("implicit", "explicit")])
    assert ds["outcome"].sel(viscosity="implicit").values.tolist() == [[0, 0]]
    assert ds["outcome"].sel(viscosity="explicit").values.tolist() == [[0, 2]]
    assert ds["outcome"].attrs["flag_meanings"].split()[2] == "diverged"
    assert np.isnan(ds["velocity_rmsep"].sel(viscosity="explicit").values[0, 1])
    assert ds["ratio_explicit_limit"].dims == ("mu_ratio",)  # once, not per integration
    b = boundaries(ds)
    assert b["implicit"][0.2] == {"stable": 10.0, "accurate": 10.0}
    assert b["explicit"][0.2] == {"stable": 0.3, "accurate": 0.3}
    # a stable but inaccurate run ends the accurate range, not the stable one
    ds["outcome"].loc[{"viscosity": "implicit"}] = [[1, 0]]
    assert boundaries(ds)["implicit"][0.2] == {"stable": 10.0, "accurate": None}
