"""launch/gear_sim.launch.py: `launch` is not installable here, so check what it names."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / "launch" / "gear_sim.launch.py"


def _node_calls() -> list[ast.Call]:
    tree = ast.parse(LAUNCH.read_text())
    return [n for n in ast.walk(tree) if isinstance(n, ast.Call)
            and isinstance(n.func, ast.Name) and n.func.id == "Node"]


def test_launch_file_parses_and_defines_generate_launch_description() -> None:
    tree = ast.parse(LAUNCH.read_text())
    names = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert "generate_launch_description" in names


def test_launch_names_installed_executables() -> None:
    setup = (ROOT / "setup.py").read_text()
    scripts = set(re.findall(r'"(\w+) = gear_sim_ros', setup))
    calls = _node_calls()
    assert calls
    for call in calls:
        kw = {k.arg: k.value for k in call.keywords}
        assert isinstance(kw["package"], ast.Name) or ast.literal_eval(kw["package"]) == (
            "gear_sim_ros")
        exe = ast.literal_eval(kw["executable"])
        assert exe in scripts, f"{exe} is not a console script of setup.py"


def test_launch_parameters_file_is_installed_config() -> None:
    text = LAUNCH.read_text()
    assert '"config", "gear_sim.yaml"' in text
    data = yaml.safe_load((ROOT / "config" / "gear_sim.yaml").read_text())
    names = {ast.literal_eval(k.value) for c in _node_calls() for k in c.keywords
             if k.arg == "name"}
    assert {f"/**/{n}" for n in names} <= set(data), (
        "each launched node's name has a section in gear_sim.yaml")
