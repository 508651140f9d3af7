"""The suite's warm `gear_sim` (warm_cli.py) gives what a plain subprocess gives."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
import warm_cli

from conftest import executable, ros_env


@pytest.mark.parametrize("args", [("params",), ("info", "no-such-recording"),
                                  ("simulate", "--set", "ra1=-1"), ("no-such-command",)])
def test_a_forked_command_is_the_subprocess_run(args: tuple[str, ...], tmp_path: Path) -> None:
    script, env = executable("gear_sim"), ros_env()
    plain = subprocess.run([script, *args], capture_output=True, text=True, cwd=tmp_path,
                           env=env, timeout=120, check=False)
    forked = warm_cli.run(script, args, tmp_path, env, 120)
    assert (forked.returncode, forked.stdout, forked.stderr) == (
        plain.returncode, plain.stdout, plain.stderr)


def test_a_forked_command_runs_in_its_cwd_and_times_out_as_subprocess_run(
        tmp_path: Path) -> None:
    script, env = executable("gear_sim"), ros_env()
    out = tmp_path / "run"
    res = warm_cli.run(script, ("simulate", "--duration", "200", "-o", "run"), tmp_path, env, 120)
    assert res.returncode == 0 and (out / "metadata.yaml").exists(), res.stderr
    with pytest.raises(subprocess.TimeoutExpired):
        warm_cli.run(script, ("simulate", "--duration", "1e9", "-o", "long"), tmp_path, env, 2)
    again = warm_cli.run(script, ("params",), tmp_path, env, 120)   # the zygote still serves
    assert again.returncode == 0 and again.stdout
