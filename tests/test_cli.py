"""Command line: outputs, bad input (exit 2, nothing written), divergence, kernel cache."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from conftest import ROOT
from mpsflow import cli

pytestmark = pytest.mark.slow  # simulations or subprocesses of seconds each

ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def mpsflow(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "mpsflow", *args], capture_output=True,
                          text=True, env=ENV, cwd=cwd, timeout=600)


def test_exact_command():
    out = mpsflow("exact", "--mu-ratio", "10", "--q-ratio", "0.4185")
    assert out.returncode == 0
    assert float(out.stdout) == pytest.approx(0.50025, abs=1e-5)
    out = mpsflow("exact", "--mu-ratio", "1", "--q-ratio", "1", "--json")
    values = json.loads(out.stdout)
    assert values["interface_height"] == pytest.approx(0.5)
    assert values["max_velocity_scaled"] == pytest.approx(1.5)


def test_run_writes_cf_netcdf(tmp_path):
    out = tmp_path / "run.nc"
    res = mpsflow("run", str(ROOT / "config" / "periodic.yaml"), "--out", str(out),
                  "--set", "w_over_l0=20")
    assert res.returncode == 0, res.stderr
    ds = xr.open_dataset(out)
    for name in ("x", "y", "station", "interface_height", "velocity_x", "velocity_x_exact"):
        assert name in ds.variables
    for name, var in ds.variables.items():
        assert var.attrs.get("units"), name
        assert var.attrs.get("long_name"), name
        assert not np.isnan(var.values).any(), name
    for key in ("Conventions", "history", "source", "interface_height_exact",
                "n_fluid_particles", "l0", "n_steps", "t_final", "wall_time_s", "steady",
                "configuration", "library_versions", "threads", "config_mu1", "config_W"):
        assert key in ds.attrs, key
    assert ds.attrs["steady"] == 1
    assert json.loads(ds.attrs["library_versions"])["numba"]
    assert ds.attrs["interface_height_exact"] == pytest.approx(0.5e-4)
    assert not list(tmp_path.glob(".*tmp"))
    same = mpsflow("compare", str(out), str(out), "--x-max", "0.2")
    assert same.returncode == 0 and "max 0.0000 W" in same.stdout, same.stdout + same.stderr
    missing = mpsflow("compare", str(out), str(tmp_path / "nothere.nc"))
    assert missing.returncode == 2 and "cannot read" in missing.stderr


BAD = [
    ("scene: periodic\nparticels: 100\n", "particels"),
    ("h1_inlet: 1.5\n", "h1_inlet"),
    ("h1_inlet: 0\n", "h1_inlet"),
    ("mu1: -1.0e-3\n", "mu1"),
    ("rho2: 0\n", "rho2"),
    ("particles: -5\n", "particles"),
    ("particles: 12.5\n", "particles"),
    ("courant: abc\n", "courant"),
    ("viscosity: semi\n", "viscosity"),
    ("scene: periodic\nw_over_l0: 20\nL: 1.0e-6\n", "L"),
    ("viscosity: explicit\nw_over_l0: 20\ndt: 1.0e-3\n", "dt"),
    ("W: [1, 2]\n", "W"),
    ("scene: [periodic\n", "YAML"),
    ("scene: pipe\n", "scene"),
    ("mu2: 0\n", "mu2"),
    ("rho1: -1000\n", "rho1"),
    ("courant: 0\n", "courant"),
    ("courant: 7\n", "courant"),
    ("scheme: fancy\n", "scheme"),
    ("threads: 0\n", "threads"),
    ("w_over_l0: 3\n", "w_over_l0"),
    ("particles: 1000\nw_over_l0: 20\n", "w_over_l0"),
    ("scene: channel\ncourant: 0.8\n", "courant"),  # beyond the channel's mapped limit
    ("scene: channel\nu1_inlet: 0.2\nu2_inlet: 0.2\ncourant: 0.3\n", "courant"),  # Re 20
    ("scene: periodic\ncourant: 0.5\n", "courant"),  # beyond the periodic map's limit
    ("gravity: [0, -9.81, 1]\n", "gravity"),
    ("scene: channel\nu1_inlet: 0.01\n", "u2_inlet"),
    ("scene: channel\nu1_inlet: 0.01\nu2_inlet: 0.01\nq_ratio: 1\n", "q_ratio"),
    ("re_over_l0: 1.0\n", "re_over_l0"),
    ("- 1\n- 2\n", "mapping"),
    ("scene: channel\nL: 1.0e-5\n", "L"),  # shorter than its inlet buffer and than W
    ("scene: channel\nW: 1.0e-4\nL: 5.0e-5\n", "L"),
    ("viscosity: explicit\nw_over_l0: 20\ndiffusion_number: 5\n", "diffusion_number"),
    ("checkpoint_interval: -1\n", "checkpoint_interval"),
    ("steady_tol: 2\n", "steady_tol"),
    ("scene: channel\nu1_inlet: -0.01\nu2_inlet: 0.01\n", "u1_inlet"),
]


def assert_one_line_naming(stderr: str, key: str):
    lines = [ln for ln in stderr.strip().splitlines() if ln]
    assert len(lines) == 1 and key in lines[0], stderr
    assert "must be" in lines[0] or "give" in lines[0] or "YAML" in lines[0] \
        or "mapping" in lines[0] or "unknown" in lines[0] or "need" in lines[0]
    assert "Traceback" not in stderr


@pytest.mark.parametrize("text, key", BAD)
def test_bad_input_exit_2_and_no_output(tmp_path, capsys, text, key):
    """Through the command's main function, in this process (the entry point as a
    process: the two tests below)."""
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(text)
    out = tmp_path / "out.nc"
    assert cli.main(["run", str(cfg), "--out", str(out)]) == 2
    assert_one_line_naming(capsys.readouterr().err, key)
    assert not out.exists() and not list(tmp_path.glob("*.nc*"))


def test_bad_input_exit_2_as_a_process(tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(BAD[1][0])
    out = tmp_path / "out.nc"
    res = mpsflow("run", str(cfg), "--out", str(out))
    assert res.returncode == 2
    assert_one_line_naming(res.stderr, BAD[1][1])
    assert not out.exists() and not list(tmp_path.glob("*.nc*"))


def test_bad_override_exit_2(tmp_path):
    out = tmp_path / "out.nc"
    res = mpsflow("run", str(ROOT / "config" / "periodic.yaml"), "--out", str(out),
                  "--set", "pressure_tol=2")
    assert res.returncode == 2 and "pressure_tol" in res.stderr and not out.exists()


def test_diverging_run_reports_cause_and_writes_nothing(tmp_path):
    out = tmp_path / "out.nc"
    # the paper's own source term, Eq. (2.16), in the coarse channel (measured: wall
    # penetration at step 31)
    res = mpsflow("run", str(ROOT / "config" / "cases" / "problem1.yaml"), "--out", str(out),
                  "--set", "scheme=paper_pnd", "--set", "particles=null",
                  "--set", "w_over_l0=16", "--set", "L=2e-4")
    assert res.returncode == 3
    assert "diverged at step" in res.stderr
    causes = ("NaN", "wall penetration", "clustering", "collapse", "blow-up", "backflow")
    assert any(cause in res.stderr for cause in causes)  # the cause, in words
    assert "region" in res.stderr and "pressure_iterations" in res.stderr  # the report
    assert not out.exists() and not list(tmp_path.glob("*.nc*"))


def test_second_process_loads_kernels_from_cache(tmp_path):
    code = (
        "from mpsflow.api import warm_up; from mpsflow.config import validate;"
        "from mpsflow import gauss_seidel, operators, linalg, viscosity;"
        "warm_up(validate({'w_over_l0': 12}));"
        "import json; print(json.dumps([len(f.stats.cache_misses) for f in "
        "(operators.number_density, linalg.pcg, gauss_seidel.pcg_sgs, viscosity.viscous_operator)]))"
    )
    run = lambda: subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                 env=ENV, timeout=600)
    run()  # fills the cache if a previous test did not
    second = run()
    assert second.returncode == 0, second.stderr
    assert json.loads(second.stdout.strip().splitlines()[-1]) == [0, 0, 0, 0]


def test_sigterm_mid_run_leaves_no_output(tmp_path):
    import signal
    import time

    out = tmp_path / "out.nc"
    proc = subprocess.Popen([sys.executable, "-m", "mpsflow", "run",
                             str(ROOT / "config" / "periodic.yaml"), "--out", str(out),
                             "--set", "w_over_l0=40", "--set", "steady_tol=1e-9",
                             "--set", "t_end=1.0"],
                            env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(6)
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=60)
    assert proc.returncode != 0
    assert not out.exists() and not list(tmp_path.glob("*.nc*")) and not list(tmp_path.glob(".*"))


def test_show_plot_keys_and_version(tmp_path, capsys):
    """A run file is summarised (figures against targets, provenance) and drawn; the keys
    are listed with their defaults; the version is single-sourced.  The run is a process
    of its own; the rest calls the command's main function."""
    from mpsflow import __version__

    out = tmp_path / "p.nc"
    res = mpsflow("run", str(ROOT / "config" / "periodic.yaml"), "--out", str(out),
                  "--set", "w_over_l0=12", "--set", "max_steps=20")
    assert res.returncode == 0, res.stderr
    capsys.readouterr()
    assert cli.main(["show", str(out)]) == 0
    shown = capsys.readouterr().out
    assert "developed velocity RMSEP" in shown
    assert "git_commit" in shown and "cpu_model" in shown
    png = tmp_path / "p.png"
    assert cli.main(["plot", str(out), "--out", str(png)]) == 0
    assert png.stat().st_size > 10_000
    capsys.readouterr()
    assert cli.main(["keys", "--json"]) == 0
    keys = capsys.readouterr().out
    assert '"scheme"' in keys and json.loads(keys)["scheme"]["default"] == "consistent"
    with pytest.raises(SystemExit):
        cli.main(["--version"])
    assert capsys.readouterr().out.strip() == f"mpsflow {__version__}"
    assert cli.main(["show", str(tmp_path / "none.nc")]) == 2
    assert "cannot read" in capsys.readouterr().err


def test_bench_takes_a_case_file_and_rejects_a_bad_one(tmp_path):
    from mpsflow.bench import bench_config

    case = str(ROOT / "config" / "cases" / "problem3.yaml")
    cfg = bench_config(None, "periodic", 1, case)
    assert (cfg["scene"], cfg["mu1"], cfg["particles"]) == ("channel", 1e-2, 20000)
    assert bench_config(5000, "periodic", 1, case)["particles"] == 5000
    bad = tmp_path / "bad.yaml"
    bad.write_text("mu1: -1.0\n")
    result = mpsflow("bench", "--case", str(bad), "--steps", "1", cwd=tmp_path)
    assert result.returncode == 2
    assert "mu1" in result.stderr and result.stderr.count("\n") == 1
    assert list(tmp_path.iterdir()) == [bad]


def test_a_long_warm_up_says_it_is_compiling_and_how_long_it_has_taken(caplog):
    """A warm-up past its notice time is compiling: it says so once, with the command
    that does it ahead, then its progress; a short one (a cache load) says nothing."""
    import logging
    import time

    from mpsflow.api import compile_notice

    caplog.set_level(logging.INFO, logger="mpsflow")
    with compile_notice(after=0.05, every=0.1):
        time.sleep(0.4)
    text = caplog.text
    assert text.count("compiling numba kernels: the first run") == 1
    assert "`mpsflow warm-up` does it ahead" in text
    assert text.count("still compiling numba kernels") >= 2
    caplog.clear()
    with compile_notice(after=5.0, every=5.0):
        time.sleep(0.01)
    assert "compiling" not in caplog.text


def test_warm_up_command_compiles_every_kernel_ahead(capsys):
    from mpsflow import cli

    assert cli.main(["warm-up", "--threads", "1"]) == 0
    assert "kernels ready in" in capsys.readouterr().out
