"""The parameter schema: defaults, validation messages, and the files generated from it."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from gear_sim_ros.errors import ParameterError
from gear_sim_ros.io.paramfile import config_yaml, load_params
from gear_sim_ros.model.schema import (
    NODE_SCOPES,
    SCHEMA,
    SPECS,
    defaults,
    parse_assignment,
    resolve,
    spec,
)

ROOT = Path(__file__).resolve().parents[1]


def test_defaults_are_the_papers_set_4_1() -> None:
    d = defaults()
    assert (d["ra1"], d["ra2"], d["d1"], d["d2"]) == (0.8, 0.8, 1.1, 1.1)
    assert (d["b0"], d["epsilon"], d["zeta"]) == (0.0, 0.1, 0.1)
    assert (d["fm"], d["fah"], d["omega_h"], d["lambda_wm"]) == (0.2, 0.05, 0.85, 1.5)


@pytest.mark.parametrize("value, words", [
    (math.nan, "not a finite number"), (math.inf, "not a finite number"),
    (-math.inf, "not a finite number"), (60.0, "out of range"), (-0.1, "out of range"),
    ("abc", "not a number"), (True, "wrong type"), ([1.0], "wrong type"),
])
def test_bad_value_names_parameter_value_and_range(value: object, words: str) -> None:
    with pytest.raises(ParameterError) as err:
        resolve({"ra1": value})
    msg = str(err.value)
    assert "'ra1'" in msg and words in msg and "[0, 50] um" in msg and repr(value) in msg


def test_unknown_name_names_the_nearest_known_ones() -> None:
    with pytest.raises(ParameterError, match=r"unknown parameter 'raa1'; did you mean ra1"):
        resolve({"raa1": 1.0})
    with pytest.raises(ParameterError, match=r"'seed'; did you mean noise_seed\? `gear_sim "
                                             r"params` lists all \d+ with their ranges"):
        resolve({"seed": 1})
    with pytest.raises(ParameterError, match=r"'zz'; no parameter is named like it"):
        resolve({"zz": 1})


def test_integer_and_choice_parameters() -> None:
    assert resolve({"wm_terms": 8.0})["wm_terms"] == 8
    with pytest.raises(ParameterError, match=r"'wm_terms' = 8\.5: wrong type"):
        resolve({"wm_terms": 8.5})
    with pytest.raises(ParameterError, match="one of 'double_flank', 'clamp', 'branch_order'"):
        resolve({"backlash_model": "soft"})
    assert parse_assignment("publish_clock=false") == ("publish_clock", False)


def test_assignment_syntax_error() -> None:
    with pytest.raises(ParameterError, match="expected NAME=VALUE"):
        parse_assignment("ra1")


def test_every_default_is_valid() -> None:
    for s in SCHEMA:
        assert s.validate(s.default) == s.default


def test_config_yaml_is_generated_from_schema() -> None:
    committed = (ROOT / "config" / "gear_sim.yaml").read_text()
    assert committed == config_yaml(), "regenerate: gear_sim params --yaml > config/gear_sim.yaml"
    data = yaml.safe_load(committed)
    # Every input of the default configuration; the derived members are comments.
    inputs = {k: v for k, v in defaults(NODE_SCOPES["gear_node"]).items()
              if SPECS[k].derived_in != SPECS["configure_by"].default}
    assert data["/**/gear_node"]["ros__parameters"] == inputs
    assert data["/**/diagnostics_node"]["ros__parameters"] == defaults(["diagnostics"])
    assert load_params(ROOT / "config" / "gear_sim.yaml") == inputs
    assert "# derived when configure_by = dimensionless: input_speed_rpm:" in committed


def test_load_params_plain_and_ros_forms(tmp_path: Path) -> None:
    plain = tmp_path / "plain.yaml"
    plain.write_text("ra1: 3.2\nzeta: 0.05\n")
    assert load_params(plain) == {"ra1": 3.2, "zeta": 0.05}
    ros = tmp_path / "ros.yaml"
    ros.write_text("/**:\n  ros__parameters:\n    d1: 1.5\n")
    assert load_params(ros) == {"d1": 1.5}


def test_load_params_errors_name_the_file(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("zeta: 9\n")
    with pytest.raises(ParameterError, match=r"bad.yaml: parameter 'zeta' = 9"):
        load_params(bad)
    with pytest.raises(ParameterError, match="cannot read"):
        load_params(tmp_path / "missing.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("a: [1,\n")
    with pytest.raises(ParameterError, match="not valid YAML"):
        load_params(broken)


def test_spec_lookup() -> None:
    assert spec("omega_h").unit == ""
    assert spec("ra1").unit == "um"
