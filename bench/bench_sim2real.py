"""Trained on the simulation, tested on the real rig: a classifier that never saw a real
record diagnoses the 61 CWRU records (4 classes: normal, inner, ball, outer).

    bash tools/bench.sh sim2real [--units 2000] [--jobs 2] [--out DIR] [--cwru DIR]
                                 [--features both|indicators|margins] [--reuse]

1. ``gear_sim dataset docs/scenarios/cwru_sim2real.yaml`` (the virtual rig over loads,
   defect sizes and positions, resonances, damping, path gains, noise, mounting, preload)
   into DIR, timed; the rate beside the kernel's own ceiling (the same records simulated
   in-process with nothing written, on every core).
2. Features, the project's own indicators (features.parquet; for the real records the
   same IndicatorStream over their imports, apps/trend.extract): the bearing lines' degree
   of cyclostationarity at BPFO, BPFI, 2 BSF and FTF (log), and the raw kurtosis and crest
   factor (log), each unit's median over its windows. Dimensionless on purpose: a level
   in g depends on the path, which the simulation does not know for a given rig.
   ``--features margins`` instead: the diagnosis's own evidence (analysis/
   bearing_diagnosis.py), the margin over its threshold of each fault type (outer, inner,
   ball, cage) of bearing 1 by each of the three methods, 12 numbers a record, each
   already a statistic against the record's own background; the real records read whole
   (10 s) and, with ``--real-window-s 2``, their last 2 s, the simulated records' length.
3. A random forest (scikit-learn) trained on the simulated units only, applied to the real
   records: accuracy and confusion matrix. With the margins, also the two questions
   apart: a fault is present where some hypothesis stands above its threshold (each
   record's own statistics, `gear_sim diagnose`'s rule, nothing learnt), and its type is
   the call of a forest trained on the simulated faults only. The reference beside them,
   measured in the same run: the same classifier trained and tested on the real records,
   leave one load out.

``--reuse`` takes the data set already in DIR (complete, from an earlier run) instead of
generating it, and then measures no rate; the simulated records' margins of an earlier
run are kept there too (margins.json, stamped with the diagnosis's source) and read back
where the diagnosis is the same.
``--features both``: the margins and the indicators side by side, 18 numbers a record.
``--compare``: beside the forest, the other classifiers of scikit-learn tried on the same
features (why the forest), and the forest on features aligned between the two domains
without labels (each domain standardized on its own statistics; CORAL, Sun, Feng & Saenko
2016): these see the real records' features, and so are no figure of a model that never
saw a real record.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from bench_cwru import default_cwru, gear_sim, manifest  # noqa: E402

SPEC = ROOT / "docs" / "scenarios" / "cwru_sim2real.yaml"
CLASSES = ("none", "inner", "ball", "outer")
FEATURES = ("bpfo", "bpfi", "bsf", "ftf", "raw_kurtosis", "raw_crest_factor")
TRUTH = {"IR": "inner", "OR": "outer", "B": "ball", "normal": "none"}


def unit_features(rows: list[dict[str, float]]) -> list[float]:
    """The median of each feature over a record's windows, logged."""
    out = []
    for name in FEATURES:
        vals = [float(r[name]) for r in rows if r.get(name) is not None
                and math.isfinite(float(r[name])) and float(r[name]) > 0]
        out.append(math.log(float(np.median(vals))) if vals else math.nan)
    return out


MARGIN_METHODS = ("drs", "cpw", "drs_kurtogram")
MARGIN_FAULTS = ("outer", "inner", "ball", "cage")


def margin_features(path: Path, window_s: float = 0.0) -> list[float]:
    """The margin (sigma over threshold) of each fault type of bearing 1 by each method,
    as `gear_sim diagnose` reads the recording."""
    from gear_sim_ros.apps.diagnose import diagnose_recording

    d = diagnose_recording(str(path), window_s=window_s).diagnosis
    return [max((h.margin for h in d.hypotheses
                 if h.fault == f and h.method == m and h.bearing == "1"), default=math.nan)
            for m in MARGIN_METHODS for f in MARGIN_FAULTS]


def diagnosis_stamp() -> str:
    """What the margins depend on: the methods read, and the diagnosis's source."""
    import hashlib

    from gear_sim_ros.analysis import bearing_diagnosis, envelope
    from gear_sim_ros.apps import diagnose

    h = hashlib.sha256(",".join(MARGIN_METHODS).encode())
    for mod in (bearing_diagnosis, envelope, diagnose):
        h.update(Path(str(mod.__file__)).read_bytes())
    return h.hexdigest()


def _unit_margins(path: Path) -> list[float]:
    from gear_sim_ros.errors import GearSimError

    try:
        return margin_features(path)
    except GearSimError:   # a unit the diagnosis refuses is left out, as a failed unit is
        return [math.nan] * (len(MARGIN_METHODS) * len(MARGIN_FAULTS))


def kernel_ceiling(seconds: float, cores: int) -> float:
    """Records per second the physics alone gives: a 2 s cwru_rig record of each class
    simulated in-process with nothing written, times the cores. Each class is run once
    for a tenth of a second first, untimed: the first call in a process loads (or
    compiles) its kernels from numba's cache, seconds that each worker of the data set
    pays once for its hundreds of records, and that read a ceiling of 0.73 records/s on a
    machine whose data set ran at 18 (2026-12-25)."""
    from gear_sim_ros.model.runner import GearboxRun

    def params(kind: str) -> dict[str, object]:
        p: dict[str, object] = {"preset": "cwru_rig"}
        if kind != "none":
            p.update({"bearing1_fault": kind, "bearing1_defect_mm": 0.4})
        return p

    for kind in CLASSES:
        warm = GearboxRun(params(kind))
        warm.step(round(0.1 * warm.fs))
    t0 = time.perf_counter()
    n = 0
    for kind in CLASSES:
        box = GearboxRun(params(kind))
        box.step(round(seconds * box.fs))
        n += 1
    return cores * n / (time.perf_counter() - t0)


def confusion(truth: list[str], called: list[str]) -> list[list[int]]:
    return [[sum(1 for t, c in zip(truth, called, strict=True) if t == a and c == b)
             for b in CLASSES] for a in CLASSES]


def show(title: str, truth: list[str], called: list[str]) -> None:
    right = sum(t == c for t, c in zip(truth, called, strict=True))
    print(f"{title}: {right}/{len(truth)} = {100 * right / len(truth):.1f} %")
    print("  truth \\ called " + "".join(f"{c:>7s}" for c in CLASSES))
    for name, row in zip(CLASSES, confusion(truth, called), strict=True):
        print(f"  {name:15s} " + "".join(f"{v:7d}" for v in row))


def missed(rows: list[dict[str, str]], called: list[str]) -> None:
    misses = [f"{r['record']} ({TRUTH[r['fault']]} {r['size_mil']} mil -> {c})"
              for r, c in zip(rows, called, strict=True) if TRUTH[r["fault"]] != c]
    print("  missed: " + ", ".join(misses))


def coral(xs: np.ndarray, xt: np.ndarray) -> np.ndarray:
    """The source features recoloured to the target's covariance and mean (CORAL: Sun,
    Feng & Saenko 2016, "Return of frustratingly easy domain adaptation"), each feature
    first scaled by the source's spread so that the unit regularization means the same
    for all."""
    from scipy import linalg

    sd = xs.std(axis=0) + 1e-9
    a, b = xs / sd, xt / sd
    eye = np.eye(a.shape[1])
    whiten = linalg.fractional_matrix_power(np.cov(a, rowvar=False) + eye, -0.5)
    colour = linalg.fractional_matrix_power(np.cov(b, rowvar=False) + eye, 0.5)
    return np.real((a - a.mean(axis=0)) @ whiten @ colour + b.mean(axis=0)) * sd


def compare(x_sim: np.ndarray, y_sim: list[str], x_real: np.ndarray, y_real: list[str],
            jobs: int) -> None:
    """Why the forest: the other classifiers on the same features, and the forest on
    features aligned between the domains, each line its count of the real records."""
    from sklearn.ensemble import (
        ExtraTreesClassifier,
        HistGradientBoostingClassifier,
        RandomForestClassifier,
    )
    from sklearn.linear_model import LogisticRegression
    from sklearn.neighbors import KNeighborsClassifier
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import SVC

    def forest() -> RandomForestClassifier:
        return RandomForestClassifier(n_estimators=300, min_samples_leaf=2, random_state=0,
                                      n_jobs=jobs)

    def z(x: np.ndarray) -> np.ndarray:
        return (x - x.mean(axis=0)) / (x.std(axis=0) + 1e-9)

    trials = [
        ("extra trees (300)", ExtraTreesClassifier(n_estimators=300, min_samples_leaf=2,
                                                   random_state=0, n_jobs=jobs),
         x_sim, x_real),
        ("gradient boosting (histogram)", HistGradientBoostingClassifier(random_state=0),
         x_sim, x_real),
        ("logistic regression", make_pipeline(StandardScaler(),
                                              LogisticRegression(max_iter=2000)),
         x_sim, x_real),
        ("SVM (RBF)", make_pipeline(StandardScaler(), SVC()), x_sim, x_real),
        ("15 nearest neighbours", make_pipeline(StandardScaler(),
                                                KNeighborsClassifier(15)), x_sim, x_real),
        ("forest, each domain standardized", forest(), z(x_sim), z(x_real)),
        ("forest, CORAL-aligned", forest(), coral(x_sim, x_real), x_real),
    ]
    n = len(y_real)
    print("  compared on the same features (the last two see the real features, unlabelled):")
    for name, model, xs, xr in trials:
        model.fit(xs, y_sim)
        right = sum(str(c) == t for c, t in zip(model.predict(xr), y_real, strict=True))
        print(f"    {name:34s} {right:3d}/{n} = {100 * right / n:.1f} %")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--units", type=int, default=2000)
    ap.add_argument("--spec", type=Path, default=SPEC, help="the data set's spec (default: "
                    "docs/scenarios/cwru_sim2real.yaml)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", type=Path, default=ROOT / "build" / "sim2real")
    ap.add_argument("--cwru", type=Path, default=default_cwru(),
                    help="the directory holding the real records' files")
    ap.add_argument("--records", type=Path, help="the real records' table (default: "
                    "CWRU/records.csv; bench/cwru_heldout.csv: the fan-end and 48 kHz "
                    "records no choice of this bench saw, as bench_cwru reads them)")
    ap.add_argument("--features", choices=("indicators", "margins", "both"),
                    default="both")
    ap.add_argument("--real-window-s", type=float, default=0.0,
                    help="margins: read the real records' last S seconds (0: whole)")
    ap.add_argument("--compare", action="store_true",
                    help="also other classifiers, and the forest on features aligned "
                    "between the domains")
    ap.add_argument("--reuse", action="store_true",
                    help="take the data set already in --out instead of generating it")
    args = ap.parse_args()
    records = args.records or args.cwru / "records.csv"
    if not records.exists():
        print(f"no records table {records}: give --cwru DIR (or --records CSV)",
              file=sys.stderr)
        return 2
    import pyarrow.parquet as pq
    from sklearn.ensemble import RandomForestClassifier

    from gear_sim_ros.apps.trend import extract

    # 1. the simulated training set
    spec = args.out.with_suffix(".yaml")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    text = args.spec.read_text()
    spec.write_text(text.replace("units: 2000", f"units: {args.units}"))
    if args.reuse:
        if not (args.out / "index.parquet").exists():
            print(f"--reuse: no data set in {args.out}", file=sys.stderr)
            return 2
        print(f"data set: reused from {args.out} (no rate measured)")
    else:
        if args.out.exists():
            # a data set from an earlier run is generated afresh (timed, and of this spec);
            # anything else there is the user's, and left alone
            if not (args.out / "units").is_dir():
                print(f"{args.out} exists and is no data set: give another --out",
                      file=sys.stderr)
                return 2
            shutil.rmtree(args.out)
            print(f"{args.out}: the earlier data set removed, to generate it afresh")
        ceiling = kernel_ceiling(2.0, args.jobs)    # first: the source may change meanwhile
        t0 = time.perf_counter()
        done = gear_sim("dataset", str(spec), "-o", str(args.out), "--jobs", str(args.jobs),
                        "--quiet")
        wall = time.perf_counter() - t0
        if done.returncode != 0:
            print(done.stderr, file=sys.stderr)
            return 1
        print(f"data set: {args.units} records of 2 s at 12 kHz in {wall:.0f} s "
              f"({args.units / wall:.2f} records/s; the kernel's ceiling on {args.jobs} "
              f"cores {ceiling:.2f} records/s, ratio {args.units / wall / ceiling:.2f}) "
              f"-> {args.out}")
    index = pq.read_table(args.out / "index.parquet").to_pylist()
    ok_units = [u for u in index if u["status"] == "ok"]
    x_sim, y_sim = [], []
    margins = args.features in ("margins", "both")
    indicators = args.features in ("indicators", "both")
    sim_margins: dict[int, list[float]] = {}
    if margins:
        from multiprocessing import Pool

        # kept beside the data set: with --reuse, the margins of an earlier run of the
        # same diagnosis (the same source of it, and the same methods) are read back
        cache = args.out / "margins.json"
        stamp = diagnosis_stamp()
        held = json.loads(cache.read_text()) if args.reuse and cache.exists() else {}
        if held.get("diagnosis") == stamp:
            sim_margins = {int(k): v for k, v in held["margins"].items()}
            print(f"simulated margins: reused from {cache}")
        else:
            if held:
                print(f"simulated margins: {cache} is of another diagnosis; read again")
            paths = [args.out / "units" / f"unit_{int(u['unit']):05d}.mcap"
                     for u in ok_units]
            with Pool(args.jobs) as pool:
                rows_sim = pool.map(_unit_margins, paths, chunksize=20)
            sim_margins = {int(u["unit"]): f for u, f in zip(ok_units, rows_sim, strict=True)}
            cache.write_text(json.dumps({"diagnosis": stamp, "margins": sim_margins}))
    by_unit: dict[int, list[dict[str, float]]] = {}
    if indicators:
        for r in pq.read_table(args.out / "features.parquet").to_pylist():
            by_unit.setdefault(int(r["unit"]), []).append(r)
    for u in ok_units:
        unit = int(u["unit"])
        if indicators and unit not in by_unit:
            continue
        # the margins first (the detection below reads them), then the indicators
        f = (sim_margins[unit] if margins else []) + (
            unit_features(by_unit[unit]) if indicators else [])
        if all(math.isfinite(v) for v in f):
            x_sim.append(f)
            y_sim.append(str(u["bearing1_fault"]))
    # 2. the real records, through the import and the same indicators
    with tempfile.TemporaryDirectory() as tmp:
        # at the simulated records' rate: every feature is read in the band it was learnt in
        rows = manifest(records, args.cwru, Path(tmp) / "manifest.csv", resample_hz=12000.0)
        imported = gear_sim("import", "--manifest", str(Path(tmp) / "manifest.csv"),
                            "-o", f"{tmp}/", "--quiet")
        if imported.returncode != 0:
            print(imported.stderr, file=sys.stderr)
            return 1
        x_real, y_real, loads = [], [], []
        for r in rows:
            path = Path(tmp) / f"rec{r['record']}"
            f = margin_features(path, args.real_window_s) if margins else []
            if indicators:
                ex = extract(path)
                f = f + unit_features([w for w in ex.rows if int(w["shaft"]) == 1])
            x_real.append(f)
            y_real.append(TRUTH[r["fault"]])
            loads.append(r["load_hp"])
    x_real_a = np.nan_to_num(np.array(x_real), nan=0.0)
    counts = {c: y_sim.count(c) for c in CLASSES}
    print(f"features: {args.features}"
          + (f", the real records' last {args.real_window_s:g} s" if args.real_window_s else ""))
    print(f"training: {len(y_sim)} simulated records {counts}; test: {len(y_real)} real records")
    if margins:
        # where the two domains part: each class's median of each fault type's best margin
        k = len(MARGIN_FAULTS)
        xs, xr = np.array(x_sim)[:, :3 * k], x_real_a[:, :3 * k]
        print("  median margin, best of the methods:  "
              + "".join(f"{f:>13s}" for f in MARGIN_FAULTS))
        for c in CLASSES:
            for label, x, y in (("simulated", xs, y_sim), ("real", xr, y_real)):
                rows_c = x[[i for i, t in enumerate(y) if t == c]]
                best = rows_c.reshape(len(rows_c), -1, k).max(axis=1)
                print(f"  {c:6s} {label:10s}" + " " * 21
                      + "".join(f"{v:13.2f}" for v in np.median(best, axis=0)))
    # 3. trained on simulation only
    model = RandomForestClassifier(n_estimators=300, min_samples_leaf=2, random_state=0,
                                   n_jobs=args.jobs)
    model.fit(np.array(x_sim), y_sim)
    called = [str(c) for c in model.predict(x_real_a)]
    show(f"trained on simulation, tested on the {len(y_real)} real records", y_real, called)
    missed(rows, called)
    if margins:
        # the two questions apart: is there a fault (the record's own statistics, as
        # `gear_sim diagnose` asks it: some hypothesis above its threshold), and which
        # (a forest trained on the simulated faults only)
        faulty = [i for i, t in enumerate(y_sim) if t != "none"]
        typer = RandomForestClassifier(n_estimators=300, min_samples_leaf=2, random_state=0,
                                       n_jobs=args.jobs)
        typer.fit(np.array(x_sim)[faulty], [y_sim[i] for i in faulty])
        present = x_real_a[:, :3 * len(MARGIN_FAULTS)].max(axis=1) > 1.0
        typed = [str(t) if p else "none" for p, t in zip(present, typer.predict(x_real_a),
                                                         strict=True)]
        show("detected by each record's own statistics (a margin over 1), typed by the "
             "forest trained on the simulated faults", y_real, typed)
        missed(rows, typed)
    if args.compare:
        compare(np.array(x_sim), y_sim, x_real_a, y_real, args.jobs)
    # the reference: real on real, leave one load out
    ref = [""] * len(y_real)
    for held in sorted(set(loads)):
        train = [i for i, ld in enumerate(loads) if ld != held]
        test = [i for i, ld in enumerate(loads) if ld == held]
        m = RandomForestClassifier(n_estimators=300, min_samples_leaf=2, random_state=0)
        m.fit(x_real_a[train], [y_real[i] for i in train])
        for i, c in zip(test, m.predict(x_real_a[test]), strict=True):
            ref[i] = str(c)
    show("reference: real records, leave one load out", y_real, ref)
    return 0


if __name__ == "__main__":
    os.environ.setdefault("PYTHONHASHSEED", "0")
    sys.exit(main())
