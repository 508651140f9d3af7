"""`gear_sim simulate` and `gear_sim params` as a user runs them (the installed console script)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from gear_sim_ros.model.integrator import simulate

from conftest import run_cli


def test_simulate_prints_summary_and_writes_npz(tmp_path: Path) -> None:
    out = tmp_path / "run.npz"
    res = run_cli("simulate", "--set", "ra1=3.2", "--set", "ra2=3.2", "--duration", "600",
                  "--settle", "200", "-o", str(out))
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    for key in ("p_peak_to_peak", "p_mean", "p_max", "p_min", "dynamic_factor",
                "contact_loss_fraction", "backside_contact_fraction"):
        assert key in summary
    data = np.load(out)
    expect = simulate({"ra1": 3.2, "ra2": 3.2}, 600)
    np.testing.assert_array_equal(data["p"], expect.p)
    keep = expect.tau >= 200
    assert summary["p_max"] == float(expect.p[keep].max())
    assert summary["p_peak_to_peak"] == float(np.ptp(expect.p[keep]))


def test_simulate_csv_and_params_file(tmp_path: Path) -> None:
    params = tmp_path / "p.yaml"
    params.write_text("gear_node:\n  ros__parameters:\n    zeta: 0.05\n")
    out = tmp_path / "run.csv"
    res = run_cli("simulate", "--params", str(params), "--set", "b0=0.5", "--duration", "50",
                  "--settle", "10", "-o", str(out))
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["parameters"]["zeta"] == 0.05
    header = out.read_text().splitlines()[0]
    from gear_sim_ros.io.arrays import COLUMNS

    assert header == ",".join(COLUMNS) and header.startswith("time_s,tau,p,velocity,mesh_force,")
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    np.testing.assert_allclose(table[:, 2], simulate({"zeta": 0.05, "b0": 0.5}, 50).p)


def test_bad_input_exits_nonzero_and_writes_nothing(tmp_path: Path) -> None:
    out = tmp_path / "run.npz"
    cases = [
        (["--set", "zeta=nan"], "parameter 'zeta' = 'nan': not a finite number"),
        (["--set", "d1=2.5"],
         "parameter 'd1' = '2.5': out of range, expected a number in [1.01, 1.99]"),
        (["--set", "wm_terms=abc"], "'wm_terms' = 'abc': not a number"),
        (["--set", "nope=1"], "unknown parameter 'nope'"),
        (["--duration", "inf"], "--duration = inf"),
        (["--duration", "10", "--settle", "20"], "must be shorter"),
    ]
    for extra, message in cases:
        res = run_cli("simulate", *extra, "-o", str(out))
        assert res.returncode == 2, (extra, res.stderr)
        assert message in res.stderr, (extra, res.stderr)
        assert "Traceback" not in res.stderr
        assert not out.exists()
    res = run_cli("simulate", "--duration", "10", "--settle", "1", "-o", str(tmp_path / "x.txt"))
    assert res.returncode == 2 and "unknown output format" in res.stderr


def test_params_markdown_lists_every_parameter() -> None:
    res = run_cli("params", "--markdown")
    assert res.returncode == 0
    assert "| `ra1` | gear_node | 0.8 | um | a number in [0, 50] um | yes |" in res.stdout
    assert "| `sample_rate_hz` |" in res.stdout


def test_docs_parameter_table_is_the_generated_one() -> None:
    readme = (Path(__file__).resolve().parents[1] / "docs" / "parameters.md").read_text()
    table = readme.split("<!-- params:begin -->\n", 1)[1].split("<!-- params:end -->", 1)[0]
    res = run_cli("params", "--markdown")
    assert table == res.stdout, "regenerate: gear_sim params --markdown into docs/parameters.md"
