"""The CWRU benchmark: every record of ../shared/cwru through `gear_sim import` and
`gear_sim diagnose`, against the truth and Smith & Randall's grades.

    bash tools/bench.sh cwru [--cwru DIR] [--jobs 2] [--out DIR] [--figure PNG] [--markdown]
    bash tools/bench.sh cwru --records bench/cwru_heldout.csv --cwru DIR    (held out)

Builds an import manifest from the data set's records.csv (file, channel, fs, units g,
rpm, bearing 6205-2RS, label), imports all records with one `gear_sim import --manifest`,
diagnoses each with `gear_sim diagnose --json` (separate processes, as a user runs them),
and prints a row per record and the totals per fault type. Beside the project's call it
prints the baseline measured in the same run: the raw signal's squared envelope spectrum
alone (the benchmark's method 1, the same scoring), `gear_sim diagnose --methods raw`.

``--records`` reads another table of the same layout, whose optional columns ``channel``,
``bearing`` and ``sha256`` name each record's channel, its bearing and the bytes it must
hold: bench/cwru_heldout.csv lists the records the diagnosis was *not* designed on (the
12 kHz fan-end faults on the fan-end channel and bearing, the 48 kHz drive-end faults at
0 hp, the normal baseline's fan-end channel), as the Data Center's files are named in
github:yyxyz/CaseWesternReserveUniversityData; a file whose SHA-256 differs is refused.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
TRUTH = {"IR": "inner", "OR": "outer", "B": "ball", "normal": "none"}
THRESHOLD = 5.0


def default_cwru() -> Path:
    return Path(os.environ.get("GEAR_SIM_CWRU", ROOT.parent / "shared" / "cwru"))


def manifest(records: Path, cwru: Path, out: Path, resample_hz: float | None = None
             ) -> list[dict[str, str]]:
    """The import manifest of a records table; each file checked against its SHA-256 where
    the table gives one (the figures are of those bytes). ``resample_hz``: every record
    imported at that rate (`gear_sim import --resample-hz`)."""
    rows = list(csv.DictReader(open(records, newline="")))
    for r in rows:
        path = cwru / r["file"]
        if not path.is_file():
            raise SystemExit(f"bench_cwru: {path} is missing ({records} lists it); "
                             f"give the directory holding the records with --cwru")
        want = r.get("sha256")
        if want:
            got = hashlib.sha256(path.read_bytes()).hexdigest()
            if got != want:
                raise SystemExit(f"bench_cwru: {path}: SHA-256 {got}, expected {want} "
                                 f"(the bytes {records} was measured on)")
    with open(out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["file", "output", "channel", "fs", "units", "rpm",
                                           "bearing", "label", "resample_hz"])
        w.writeheader()
        for r in rows:
            w.writerow({"file": str(cwru / r["file"]), "output": f"rec{r['record']}",
                        "channel": r.get("channel") or f"X{int(r['record']):03d}_DE_time",
                        "fs": r["fs_hz"], "units": "g", "rpm": r["rpm"],
                        "bearing": r.get("bearing") or "6205-2RS",
                        "label": TRUTH[r["fault"]],
                        "resample_hz": "" if resample_hz is None else f"{resample_hz:g}"})
    return rows


def gear_sim(*args: str) -> subprocess.CompletedProcess[str]:
    """The installed command, as a user runs it (tools/env.sh puts it on PATH)."""
    exe = shutil.which("gear_sim")
    cmd = [exe] if exe else [sys.executable, "-m", "gear_sim_ros.apps.cli"]
    return subprocess.run([*cmd, *args], capture_output=True, text=True, check=False)


def raw_call(result: dict[str, Any]) -> str:
    """The baseline: what the raw SES alone (method 1) would call, same scoring and rule."""
    margin = {f: by["raw"]["score"] / by["raw"]["threshold"]
              for f, by in result["scores"].items() if "raw" in by}
    races = {f: v for f, v in margin.items() if f != "cage"}
    best = max(races, key=lambda f: races[f])
    if races[best] > 1.0:
        return best
    return "ball" if margin.get("cage", 0.0) > 1.0 else "none"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cwru", type=Path, default=default_cwru(),
                    help="the directory holding the records' files")
    ap.add_argument("--records", type=Path, help="the records table (default: "
                    "CWRU/records.csv, the design set; bench/cwru_heldout.csv: held out)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", type=Path, help="keep the recordings here (default: a temp dir)")
    ap.add_argument("--figure", help="write the benchmark's figure here")
    ap.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    ap.add_argument("--doc", type=Path, help="write the totals and the Markdown table into "
                    "this page between its <!-- SECTION --> markers")
    ap.add_argument("--section", default=None, help="the --doc section's marker (default: "
                    "cwru-results, or cwru-heldout-results with --records)")
    args = ap.parse_args()
    records = args.records or args.cwru / "records.csv"
    if not records.is_file():
        print(f"bench_cwru: no records table {records}", file=sys.stderr)
        return 2
    design = args.records is None
    section = args.section or ("cwru-results" if design else "cwru-heldout-results")
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp) / "cwru"
        m = Path(tmp) / "manifest.csv"
        rows = manifest(records, args.cwru, m)
        imp = gear_sim("import", "--manifest", str(m), "-o", f"{out}/", "--quiet")
        if imp.returncode != 0:
            print(imp.stderr, file=sys.stderr)
            return 1

        def diag(r: dict[str, str], *more: str) -> dict[str, Any]:
            p = gear_sim("diagnose", str(out / f"rec{r['record']}"), "--json", *more)
            if p.returncode != 0:
                raise RuntimeError(f"record {r['record']}: {p.stderr.strip()}")
            return dict(json.loads(p.stdout))

        def raw(r: dict[str, str]) -> dict[str, Any]:
            return diag(r, "--methods", "raw")

        with ThreadPoolExecutor(max(1, args.jobs)) as pool:
            results = list(pool.map(diag, rows))
            baselines = list(pool.map(raw, rows))
    table = []
    for r, res, base in zip(rows, results, baselines, strict=True):
        truth = TRUTH[r["fault"]]
        table.append({"record": r["record"], "truth": truth, "size": r["size_mil"],
                      "position": r["position"], "load_hp": r["load_hp"],
                      "grade": r["smith_randall_grade"], "call": res["fault"],
                      "score": res["score"], "threshold": res["threshold"],
                      "method": res["method"], "raw_call": raw_call(base),
                      "speed_hz": res["speed_hz"], "nominal_hz": res["nominal_speed_hz"],
                      "group": f"{r.get('bearing') or '6205-2RS'} at "
                               f"{float(r['fs_hz']) / 1000:g} kHz"})
    target = 50 if design else None
    text = report(table, args.markdown, target)
    print("\n".join(text))
    if args.doc:
        cmd = "bash tools/bench.sh cwru" + ("" if design else
                                            f" --records {records} --cwru DIR")
        write_doc(args.doc, report(table, True, target), section, f"{cmd} --doc {args.doc}")
    if args.figure:
        figure(table, args.figure, "12 kHz drive end" if design else "held out")
    return 0


def write_doc(page: Path, lines: list[str], section: str, command: str) -> None:
    """The page's results section, between its markers, replaced by this run's."""
    start, end = f"<!-- {section} -->", f"<!-- /{section} -->"
    text = page.read_text()
    if start not in text or end not in text:
        raise SystemExit(f"{page}: no {start} ... {end} section")
    head, rest = text.split(start, 1)
    _, tail = rest.split(end, 1)
    body = "\n".join(["", f"Measured by `{command}`:",
                       "", *lines, ""])
    page.write_text(head + start + body + end + tail)


def report(table: list[dict[str, Any]], markdown: bool, target: int | None = 50
           ) -> list[str]:
    out: list[str] = []
    say = out.append          # the lines are collected; the caller prints them
    sep = " | " if markdown else "  "
    head = ["record", "truth", "size mil", "pos", "hp", "S&R", "call", "score/thr",
            "by", "raw SES alone"]
    if markdown:
        say("| " + " | ".join(head) + " |")
        say("|" + "---|" * len(head))
    else:
        say(sep.join(f"{h:>9}" for h in head))
    for t in table:
        ok = "" if t["call"] == t["truth"] else " (miss)"
        cells = [t["record"], t["truth"], t["size"], t["position"] or "-", t["load_hp"],
                 t["grade"] or "-", t["call"] + ok, f"{t['score'] / t['threshold']:.2f}",
                 t["method"], t["raw_call"]]
        say(("| " + " | ".join(str(c) for c in cells) + " |") if markdown
              else sep.join(f"{c!s:>9}" for c in cells))
    faults = [t for t in table if t["truth"] != "none"]
    say("")
    for kind in ("inner", "ball", "outer"):
        rows = [t for t in faults if t["truth"] == kind]
        right = sum(t["call"] == kind for t in rows)
        base = sum(t["raw_call"] == kind for t in rows)
        wrong = sum(t["call"] not in (kind, "none") for t in rows)
        say(f"{kind:6}: {right:2d} of {len(rows):2d} named right ({wrong} wrong type, "
              f"{len(rows) - right - wrong} none); raw SES alone {base}")
    right = sum(t["call"] == t["truth"] for t in faults)
    base = sum(t["raw_call"] == t["truth"] for t in faults)
    normal = [t for t in table if t["truth"] == "none"]
    aim = f" (target {target})" if target is not None else ""
    say(f"fault records named right: {right} of {len(faults)}{aim}; baseline, the "
          f"raw SES alone, same run: {base} of {len(faults)}")
    groups = sorted({t["group"] for t in faults})
    for g in groups if len(groups) > 1 else []:
        rows = [t for t in faults if t["group"] == g]
        say(f"{g}: {sum(t['call'] == t['truth'] for t in rows)} of {len(rows)} named right "
            f"(raw SES alone {sum(t['raw_call'] == t['truth'] for t in rows)})")
    for t in normal:
        say(f"normal baseline {t['record']}: {t['call']} (score/threshold "
              f"{t['score'] / t['threshold']:.2f}; target none)")
    bad = [t for t in faults if t["grade"] in ("Y1", "Y2") and t["call"] not in
           (t["truth"], "none")]
    missed = [t for t in faults if t["grade"] in ("Y1", "Y2") and t["call"] == "none"]
    if any(t["grade"] for t in faults):     # a table with Smith & Randall's grades
        say(f"Y1/Y2 records given a wrong type: {len(bad)} "
            f"({', '.join(t['record'] for t in bad) or 'none'}; target 0); "
            f"Y1/Y2 called none: {len(missed)} "
            f"({', '.join(t['record'] for t in missed) or '-'})")
    dev = [abs(t["speed_hz"] / t["nominal_hz"] - 1) * 100 for t in table if t["call"] != "none"]
    if dev:
        dev.sort()
        say(f"refined speed against the nominal rpm, where a fault was named: median "
              f"{dev[len(dev) // 2]:.2f} %, largest {dev[-1]:.2f} %")
    if markdown:   # the totals as a list under the table
        n = len(table) + 2
        out[n + 1:] = [f"- {line}" for line in out[n + 1:] if line]
    return out


def figure(table: list[dict[str, Any]], path: str, title: str = "12 kHz drive end") -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"inner": "tab:purple", "outer": "tab:red", "ball": "tab:orange",
               "none": "tab:gray", "cage": "tab:green"}
    fig, ax = plt.subplots(figsize=(12, 4.2), constrained_layout=True)
    for i, t in enumerate(table):
        v = t["score"] / t["threshold"]
        ax.bar(i, v, color=colours[t["truth"]], edgecolor="k" if t["call"] == t["truth"]
               else "none", hatch="" if t["call"] == t["truth"] else "//", alpha=0.85)
        ax.text(i, max(v, 0) + 0.05, t["call"][0].upper() if t["call"] != "none" else "-",
                ha="center", fontsize=7)
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.set_xticks(range(len(table)), [t["record"] for t in table], rotation=90, fontsize=7)
    ax.set_ylabel("score / threshold (deciding call)")
    ax.set_title(f"CWRU {title}: bar colour = truth (purple inner, red outer, orange "
                 "ball, grey normal); letter = call; hatched = miss", fontsize=9)
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
