"""`gear_sim dataset`: populations of labelled gearboxes, as a PHM team runs them."""

from __future__ import annotations

import json
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from gear_sim_ros.io.dataset import DataSet

from conftest import executable, ros_env, run_cli

SPEC = """units: 6
seed: 7
duration_s: 1.0
channels: [acceleration, tacho, dte_um]
parameters:
  input_speed_rpm: {uniform: [2500, 3500]}
  ra1: {normal: [0.8, 0.1]}
  zeta: {value: 0.08}
  crack1_severity: {choice: [0.0, 0.3]}
faults:
  - {fault: spall2, probability: 0.5, tooth: {integer: [0, 15]}, onset_s: {uniform: [0.2, 0.6]},
     initial: {uniform: [2, 5]}, rate_per_s: {uniform: [0, 10]}}
  - {fault: bearing1_inner, probability: 0.5, onset_s: {uniform: [0.2, 0.4]},
     initial: {uniform: [0.01, 0.02]}, rate_per_s: {value: 0.0}}
operating:
  - {at_s: {uniform: [0.3, 0.5]}, over_s: 0.3, ramp: {input_torque_nm: {uniform: [2000, 3000]}}}
"""


def same(a: pa.Table, b: pa.Table) -> bool:
    """The same schema and values, NaN equal to NaN in the same place (a label that does
    not apply, such as a stage the unit's gearbox lacks, is NaN; arrow's equals says
    NaN != NaN)."""
    return bool(a.schema == b.schema and a.to_pandas().equals(b.to_pandas()))


def make(tmp: Path, text: str = SPEC, name: str = "spec.yaml") -> Path:
    p = tmp / name
    p.write_text(text)
    return p


@pytest.fixture(scope="module")
def fleet(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("fleet")
    res = run_cli("dataset", str(make(d)), "-o", str(d / "out"), "--jobs", "2")
    assert res.returncode == 0, res.stderr
    assert "6 of 6 units" in res.stderr
    return d


def test_a_data_set_has_its_files_readers_and_ground_truth(fleet: Path) -> None:
    ds = DataSet(fleet / "out")
    index = ds.index()
    assert list(index.unit) == list(range(6)) and set(index.status) == {"ok"}
    for col in ("input_speed_rpm", "ra1", "zeta", "crack1_severity", "spall2_occurs",
                "spall2_onset_s", "operating0_at_s", "operating0_input_torque_nm"):
        assert col in index.columns
    assert index.input_speed_rpm.between(2500, 3500).all() and (index.zeta == 0.08).all()
    features = ds.features()
    for col in ("unit", "time_s", "shaft", "fm4", "na4", "ser", "crack1_severity",
                "spall2_depth_um", "scenario_step"):
        assert col in features.columns
    assert set(features.unit) == set(range(6))
    # the labels are the recorded ground truth: a unit's crack is its drawn one, and so is
    # its bearing fault, from its onset on
    for _, row in index.iterrows():
        labels = features[features.unit == row.unit].crack1_severity
        assert (labels == row.crack1_severity).all()
        own = features[features.unit == row.unit]
        after = own[own.start_s > row.bearing1_inner_onset_s].bearing1_inner_ns
        before = own[own.time_s < row.bearing1_inner_onset_s].bearing1_inner_ns
        assert (before == 0.0).all()
        assert (after == (row.bearing1_inner_initial if row.bearing1_inner_occurs else 0.0)).all()
    assert index.bearing1_inner_occurs.any() and not index.bearing1_inner_occurs.all()
    polars = ds.features("polars")
    assert polars.shape == features.shape
    t, a = ds.signal(2, "acceleration")
    assert t.size == a.size and t[-1] > 0.99 and np.isfinite(a).all()
    assert abs(np.median(np.diff(t)) - 1 / 51200) < 1e-9
    with pytest.raises(Exception, match="channel 'p' is not in this data set"):
        ds.signal(2, "p")
    manifest = json.loads((fleet / "out" / "manifest.json").read_text())
    assert manifest["seed"] == 7 and manifest["complete"] and manifest["spec"].startswith("units")
    assert manifest["channels"]["acceleration"]["sample_rate_hz"] == 51200.0
    assert manifest["gearbox_of_unit_0"]["teeth1"] == 16
    # the unit's scenario file reruns it alone
    scenario = (fleet / "out" / "units" / "unit_00002.yaml").read_text()
    assert "input_speed_rpm" in scenario and "noise_seed" in scenario


def test_readme_classifier_lines_run(fleet: Path) -> None:
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.model_selection import GroupShuffleSplit

    f = DataSet(fleet / "out").features()
    f = f[f.shaft == 1]
    x = f[["fm4", "na4", "nb4", "er", "ser", "env_shaft1", "raw_kurtosis"]]
    y = f.crack1_severity > 0
    train, test = next(GroupShuffleSplit(test_size=0.34, random_state=0).split(x, y, f.unit))
    model = RandomForestClassifier(random_state=0).fit(x.iloc[train], y.iloc[train])
    assert 0.0 <= model.score(x.iloc[test], y.iloc[test]) <= 1.0
    assert y.any() and not y.all()            # both classes in this population


def test_one_unit_alone_equals_it_in_the_whole_run(fleet: Path, tmp_path: Path) -> None:
    res = run_cli("dataset", str(make(tmp_path)), "-o", str(tmp_path / "one"), "--unit", "4")
    assert res.returncode == 0, res.stderr
    alone = pq.read_table(tmp_path / "one" / "units" / "unit_00004.parquet").to_pandas()
    whole = pq.read_table(fleet / "out" / "units" / "unit_00004.parquet").to_pandas()
    assert alone.equals(whole)
    a1 = DataSet(tmp_path / "one").signal(4, "acceleration")[1]
    a2 = DataSet(fleet / "out").signal(4, "acceleration")[1]
    np.testing.assert_array_equal(a1, a2)
    assert not (tmp_path / "one" / "units" / "unit_00003.json").exists()


def test_dask_cluster_gives_the_same_data_set(fleet: Path, tmp_path: Path) -> None:
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        res = run_cli("dataset", str(make(tmp_path)), "-o", str(tmp_path / "dask"),
                      "--scheduler", cluster.scheduler_address, "--quiet")
    assert res.returncode == 0, res.stderr
    for name in ("features.parquet", "index.parquet"):
        local = pq.read_table(fleet / "out" / name)
        remote = pq.read_table(tmp_path / "dask" / name)
        assert same(remote, local), name


def test_killed_run_resumes_and_leaves_nothing_that_looks_finished(fleet: Path,
                                                                    tmp_path: Path) -> None:
    spec = make(tmp_path)
    out = tmp_path / "killed"
    proc = subprocess.Popen([executable("gear_sim"), "dataset", str(spec), "-o", str(out),
                             "--quiet"], env=ros_env(), stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while not (out / "units" / "unit_00001.json").exists():
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    units = out / "units"
    done = {p.stem for p in units.glob("*.json")}
    assert done and "unit_00005" not in done
    for f in units.iterdir():               # every file there belongs to a finished unit
        assert f.stem in done, f
    assert not (out / "features.parquet").exists()
    stamps = {p.name: p.stat().st_mtime_ns for p in units.glob("*.json")}
    res = run_cli("dataset", str(spec), "-o", str(out), "--quiet")
    assert res.returncode == 0, res.stderr
    for name, stamp in stamps.items():      # finished units were skipped
        assert (units / name).stat().st_mtime_ns == stamp
    assert same(pq.read_table(out / "features.parquet"),
                pq.read_table(fleet / "out" / "features.parquet"))


def test_a_data_set_resumes_only_with_the_spec_that_began_it(fleet: Path,
                                                              tmp_path: Path) -> None:
    """Another seed or distribution into a finished DIR is refused, naming the spec, and
    nothing there changes (its units would be skipped and mixed in as this spec's); the
    same spec with more units extends it; a data set from before the stamp is checked
    against its manifest's spec."""
    import shutil

    out = tmp_path / "out"
    shutil.copytree(fleet / "out", out)
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()}
    for changed in (SPEC.replace("seed: 7", "seed: 8"),
                    SPEC.replace("{normal: [0.8, 0.1]}", "{normal: [0.9, 0.1]}")):
        res = run_cli("dataset", str(make(tmp_path, changed, "other.yaml")), "-o", str(out),
                      "--quiet")
        assert res.returncode != 0
        assert "another spec" in res.stderr and "spec.yaml" in res.stderr, res.stderr
        assert {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()} == before
    (out / "spec_stamp.json").unlink()            # as a data set written before the stamp
    res = run_cli("dataset", str(make(tmp_path, SPEC.replace("seed: 7", "seed: 8"),
                                      "other.yaml")), "-o", str(out), "--quiet")
    assert res.returncode != 0 and "another spec" in res.stderr, res.stderr
    res = run_cli("dataset", str(make(tmp_path, SPEC.replace("units: 6", "units: 7"),
                                      "more.yaml")), "-o", str(out), "--quiet")
    assert res.returncode == 0, res.stderr
    index = DataSet(out).index()
    assert list(index.unit) == list(range(7))
    unit0 = out / "units" / "unit_00000.json"
    assert unit0.stat().st_mtime_ns == before[unit0]       # the finished units were kept
    extended = pq.read_table(out / "features.parquet").to_pandas()
    first = extended[extended.unit < 6].reset_index(drop=True)
    assert first.equals(pq.read_table(fleet / "out" / "features.parquet").to_pandas())
    assert (extended.unit == 6).any()


def test_a_unit_that_fails_is_reported_and_the_run_goes_on(tmp_path: Path) -> None:
    spec = make(tmp_path, """units: 3
seed: 1
duration_s: 2.0
parameters:
  configure_by: {value: dimensionless}
  zeta: {value: 0.0}
  epsilon: {value: 0.9}
  omega_h: {choice: [0.85, 2.0]}
""")
    res = run_cli("dataset", str(spec), "-o", str(tmp_path / "f"), "--quiet")
    assert res.returncode == 0, res.stderr
    manifest = json.loads((tmp_path / "f" / "manifest.json").read_text())
    index = DataSet(tmp_path / "f").index()
    failed = index[index.status == "failed"]
    assert len(failed) >= 1 and (index.omega_h[index.status == "failed"] == 2.0).all()
    assert {f["unit"] for f in manifest["failed"]} == set(failed.unit)
    assert all("non-finite" in f["error"] and f["seed"] == [1, f["unit"]]
               for f in manifest["failed"])
    ok = index[index.status == "ok"]
    for u in ok.unit:
        assert (tmp_path / "f" / "units" / f"unit_{u:05d}.mcap").is_file()
    for u in failed.unit:
        assert not (tmp_path / "f" / "units" / f"unit_{u:05d}.mcap").exists()


@pytest.mark.parametrize(("text", "words"), [
    ("units: 2\nseed: 1\nduration_s: 1\nparameters:\n  ra9: {value: 1}\n",
     ["parameters.ra9", "unknown parameter"]),
    ("units: 2\nseed: 1\nduration_s: 1\nparameters:\n  ra1: {normal: [0.5, 1.0]}\n",
     ["parameters.ra1", "normal", "outside", "clip"]),
    ("units: 2\nseed: 1\nduration_s: 1\nparameters:\n  zeta: {uniform: [0.1, 3]}\n",
     ["parameters.zeta", "outside", "[0, 2]"]),
    ("units: 2\nseed: 1\nduration_s: 1\nfaults:\n  - {fault: crack1, tooth: {integer: [10, 20]},"
     " onset_s: {value: 0.1}, initial: {value: 0.1}, rate_per_s: {value: 0}}\n",
     ["faults[0].tooth", "tooth 20", "0 .. 15"]),
    ("units: 2\nseed: 1\nduration_s: 1\nparameters:\n  zeta: {gauss: [0.1, 3]}\n",
     ["parameters.zeta", "exactly one of"]),
    ("units: 2\nseed: 1\nduration_s: 1\nfaults:\n  - {fault: bearing2_ball, tooth: {value: 3},"
     " onset_s: {value: 0.1}, initial: {value: 0.01}, rate_per_s: {value: 0}}\n",
     ["faults[0].tooth", "bearing's fault", "no tooth"]),
    ("units: 2\nseed: 1\nduration_s: 1\nfaults:\n  - {fault: bearing5_outer,"
     " onset_s: {value: 0.1}, initial: {value: 0.01}, rate_per_s: {value: 0}}\n",
     ["faults[0].fault", "bearing1_outer", "bearing4b_cage"]),
    ("units: 2\nseed: 1\nduration_s: 1\nfaults:\n  - {fault: bearing3_outer,"
     " onset_s: {value: 0.1}, initial: {value: 0.01}, rate_per_s: {value: 0}}\n",
     ["bearing 3 is on shaft 3", "shafts 1 .. 2"]),
    ("units: 0\nseed: 1\nduration_s: 1\n", ["units", ">= 1"]),
    ("units: 2\nseed: 1\nduration_s: 1\nchannels: [accel]\n", ["channels", "'accel'"]),
])
def test_bad_specs_are_refused_before_any_unit_runs(tmp_path: Path, text: str,
                                                    words: list[str]) -> None:
    out = tmp_path / "out"
    res = run_cli("dataset", str(make(tmp_path, text)), "-o", str(out))
    assert res.returncode == 2, res.stderr
    for w in words:
        assert w in res.stderr, res.stderr
    assert not out.exists()


def test_unwritable_output_is_refused(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    res = run_cli("dataset", str(make(tmp_path)), "-o", str(blocker / "out"))
    assert res.returncode == 2 and "cannot write the data set there" in res.stderr


def test_the_documented_spec_and_the_issue_form_are_accepted(tmp_path: Path) -> None:
    from gear_sim_ros.model.population import Population

    readme = (Path(__file__).resolve().parents[1] / "docs" / "datasets.md").read_text()
    start = readme.index("    units: 1000\n")
    block = readme[start:readme.index("\n\n", start)]
    text = "\n".join(line[4:] for line in block.splitlines())
    pop = Population.load(make(tmp_path, text, "readme.yaml"))
    assert pop.units == 1000 and len(pop.faults) == 2 and len(pop.operating) == 1
    draws = [pop.draw(k) for k in range(200)]
    assert 0.15 < np.mean([d["faults"][0]["occurs"] for d in draws]) < 0.45
    assert 0.1 < np.mean([d["faults"][1]["occurs"] for d in draws]) < 0.3
    assert "bearing1_fault: outer" in pop.scenario_text(next(
        k for k, d in enumerate(draws) if d["faults"][1]["occurs"]))
    k = pop.draw(17)
    assert k == pop.draw(17) and k != pop.draw(18)
    issue = "units: 20\nseed: 7\nduration_s: 2.0\nparameters:\n" \
            "  input_speed_rpm: {uniform: [1500, 3000]}\n  ra1: {normal: [0.8, 0.1]}\n" \
            "  zeta: {value: 0.08}\n  crack1_severity: {choice: [0.0, 0.2, 0.4]}\n"
    assert Population.load(make(tmp_path, issue, "issue.yaml")).units == 20
