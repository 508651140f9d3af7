"""Presets: what each one is, the levels docs/presets.md states for it, and the shipped
params files."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from gear_sim_ros.analysis.severity import iso_zone
from gear_sim_ros.apps.preset_levels import levels
from gear_sim_ros.io.paramfile import load_params, preset_yaml
from gear_sim_ros.model.presets import PRESETS
from gear_sim_ros.model.schema import resolve

ROOT = Path(__file__).resolve().parents[1]


def _documented() -> dict[str, list[list[str]]]:
    """docs/presets.md's table: preset -> its rows (one per stage)."""
    text = (ROOT / "docs" / "presets.md").read_text()
    body = text.split("<!-- presets:begin -->")[1].split("<!-- presets:end -->")[0]
    rows: dict[str, list[list[str]]] = {}
    name = ""
    for line in body.strip().splitlines()[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        name = cells[0] or name
        rows.setdefault(name, []).append(cells)
    return rows


@pytest.mark.parametrize("name", list(PRESETS))
def test_each_preset_gives_the_levels_its_docs_state(name: str) -> None:
    doc = _documented()[name]
    lv = levels(name)
    assert len(lv["stages"]) == len(doc)
    for st, row in zip(lv["stages"], doc, strict=True):
        assert st["teeth"] == row[2]
        for key, col in (("input_speed_rpm", 3), ("natural_frequency_hz", 4),
                         ("mesh_frequency_hz", 5), ("static_deflection_um", 7)):
            if row[col] == "—":        # a machine without a mesh has no pair to measure
                assert math.isnan(st[key]), key
                continue
            assert st[key] == pytest.approx(float(row[col]), rel=0.01), key
        assert st["regime"] == row[8]
    assert lv["acceleration_rms_m_s2"] == pytest.approx(float(doc[0][9]), rel=0.05)
    assert lv["velocity_rms_10_1000hz_mm_s"] == pytest.approx(float(doc[0][11]), rel=0.05)
    assert iso_zone(lv["velocity_rms_10_1000hz_mm_s"]) == doc[0][12]


def test_the_realistic_presets_deflect_a_few_micrometres() -> None:
    for name in ("industrial", "phm09_two_stage"):
        for st in levels(name, 2.0)["stages"]:
            assert 1.0 < st["static_deflection_um"] < 10.0, (name, st)


def test_phm09_has_the_published_teeth_tacho_and_sample_rate() -> None:
    v = resolve({"preset": "phm09_two_stage"})
    assert (v["teeth1"], v["teeth2"], v["stage2_teeth1"], v["stage2_teeth2"]) == (32, 96, 48, 80)
    assert v["tacho_ppr"] == 10 and v["accel_rate_hz"] == pytest.approx(66666.667)
    assert v["input_speed_rpm"] == 1800.0 and v["bearing1_elements"] == 8


def test_a_value_given_with_a_preset_applies_over_it() -> None:
    v = resolve({"preset": "industrial", "input_speed_rpm": 1000.0})
    assert v["input_speed_rpm"] == 1000.0 and v["teeth1"] == 23


def test_an_unknown_preset_is_refused_naming_the_presets() -> None:
    with pytest.raises(Exception, match="industrial"):
        resolve({"preset": "windmill"})


@pytest.mark.parametrize("name", list(PRESETS))
def test_the_shipped_params_file_is_the_preset(name: str) -> None:
    path = ROOT / "config" / f"preset_{name}.yaml"
    assert path.read_text() == preset_yaml(name), \
        f"regenerate: gear_sim params --yaml --preset {name} > config/preset_{name}.yaml"
    given = load_params(str(path))
    assert resolve(given) == resolve({"preset": name})
    assert re.search(rf"preset: {name}\b", path.read_text())
