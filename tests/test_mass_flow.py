"""A channel inlet given by mass flow rates per unit depth: the same case as its
volumetric form, and one clear line for an incomplete or inconsistent combination."""
import math

import pytest

from mpsflow.config import ConfigError, resolution, validate
from mpsflow.exact import interface_height
from mpsflow.scene import inlet_velocities

# water below oil-like liquid 1: rho1 850, rho2 1000 kg m-3, W 100 um
BASE = {"scene": "channel", "W": 1e-4, "L": 3e-4, "w_over_l0": 20, "rho1": 850.0,
        "rho2": 1000.0, "mu1": 5e-3, "mu2": 1e-3, "h1_inlet": 0.4}


def test_mass_flow_rates_give_the_volumetric_inlet_they_imply():
    m1, m2 = 3.4e-4, 6e-4  # kg m-1 s-1
    by_mass = validate({**BASE, "m1_inlet": m1, "m2_inlet": m2})
    q1, q2 = m1 / 850.0, m2 / 1000.0  # m2 s-1 per unit depth
    by_volume = validate({**BASE, "q_ratio": q1 / q2, "u_mean": (q1 + q2) / 1e-4})
    assert by_mass["q_ratio"] == pytest.approx(0.4 / 0.6, rel=1e-12)
    assert by_mass["u_mean"] == pytest.approx(0.01, rel=1e-12)
    rows = resolution(by_mass)[1]
    assert inlet_velocities(by_mass, rows) == pytest.approx(inlet_velocities(by_volume, rows),
                                                            rel=1e-12)
    # the plug delivers the mass it was given: rho_k u_k h_k W
    u1, u2, rows1 = inlet_velocities(by_mass, rows)
    h = rows1 / rows
    assert 850.0 * u1 * h * 1e-4 == pytest.approx(m1, rel=1e-12)
    assert 1000.0 * u2 * (1 - h) * 1e-4 == pytest.approx(m2, rel=1e-12)
    # the developed interface follows from the volumetric ratio the masses imply
    assert interface_height(by_mass["q_ratio"], 5.0) == pytest.approx(
        interface_height(q1 / q2, 5.0), rel=1e-12)


def test_total_and_ratio_are_the_same_inlet_and_validation_is_idempotent():
    a = validate({**BASE, "m1_inlet": 3.4e-4, "m2_inlet": 6e-4})
    b = validate({**BASE, "m_total": 9.4e-4, "m_ratio": 3.4e-4 / 6e-4})
    assert b["q_ratio"] == pytest.approx(a["q_ratio"], rel=1e-12)
    assert b["u_mean"] == pytest.approx(a["u_mean"], rel=1e-12)
    assert validate(a) == a and validate(b) == b


@pytest.mark.parametrize("extra, key", [
    ({"m1_inlet": 3e-4}, "m2_inlet"),                              # incomplete
    ({"m_ratio": 0.5}, "m_total"),
    ({"m1_inlet": 3e-4, "m_ratio": 0.5}, "m1_inlet"),              # a mix of the pairs
    ({"m1_inlet": 3e-4, "m2_inlet": 6e-4, "q_ratio": 2.0}, "q_ratio"),   # inconsistent
    ({"m1_inlet": 3e-4, "m2_inlet": 6e-4, "u_mean": 0.05}, "u_mean"),
    ({"m1_inlet": 3e-4, "m2_inlet": 6e-4, "u1_inlet": 0.01, "u2_inlet": 0.01}, "u1_inlet"),
    ({"m1_inlet": 1e-12, "m2_inlet": 1e-12}, "u_mean"),            # implies u below 1e-6
    ({"scene": "periodic", "m1_inlet": 3e-4, "m2_inlet": 6e-4}, "m1_inlet"),
])
def test_an_incomplete_or_inconsistent_combination_is_one_line_naming_the_key(extra, key):
    with pytest.raises(ConfigError) as err:
        validate({**BASE, **extra})
    text = str(err.value)
    assert "\n" not in text and (f"'{key}'" in text or f"{key} =" in text), text


def test_the_command_line_refuses_an_inconsistent_combination_with_exit_2(tmp_path,
                                                                           capsys):
    from mpsflow import cli

    case = tmp_path / "case.yaml"
    case.write_text("scene: channel\nrho1: 850\nm1_inlet: 3.4e-4\nm2_inlet: 6.0e-4\n"
                    "q_ratio: 2\n")
    out = tmp_path / "run.nc"
    assert cli.main(["run", str(case), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'q_ratio'" in err[0] and "mass flow rates" in err[0]
    assert not list(tmp_path.glob("run*"))
    assert math.isfinite(validate({"scene": "channel", "rho1": 850, "m1_inlet": 3.4e-4,
                                   "m2_inlet": 6e-4})["u_mean"])
