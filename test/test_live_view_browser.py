"""The shipped Lichtblick layout in the real Lichtblick web app (../shared/lichtblick), on a
live foxglove_node, with one competing CPU-bound process: the layout is not refused, every
panel type is known, and every plot draws.

A plot "draws" when its tile of the screenshot holds coloured pixels beyond its legend's
chips: an empty Lichtblick plot is white and grey (0 coloured pixels; about 60 per legend
chip), a drawn one has hundreds to thousands. Skips, saying why, where chromium or the
app's bundle is absent (.ci/run installs chromium).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from test_foxglove import Logged

from conftest import ROOT, ros_env
from rosutil import NodeProcess

# Deadlines under load are what these check: run alone, not beside a second worker.
pytestmark = pytest.mark.serial

VIEW = ROOT.parent / "shared" / "lichtblick" / "view.sh"
LAYOUT = ROOT / "docs" / "foxglove" / "gear_sim_lichtblick.json"
DRAWN = 100            # coloured pixels beyond the legend chips that make a plot "drawn"
PER_LEGEND_CHIP = 80


def coloured_pixels(png: Path, rect: list[int]) -> int:
    from PIL import Image

    x, y, w, h = rect
    img = np.asarray(Image.open(png).convert("RGB")).astype(int)[y:y + h, x:x + w]
    return int(((img.max(axis=2) - img.min(axis=2)) > 60).sum())


@pytest.mark.skipif(shutil.which("chromium") is None,
                    reason="no chromium here (apt-get install chromium; .ci/run does)")
@pytest.mark.skipif(not VIEW.exists(), reason=f"no Lichtblick bundle at {VIEW.parent}")
def test_shipped_lichtblick_layout_opens_and_every_panel_draws_under_load(
        tmp_path: Path) -> None:
    # The competing process runs at the browser's priority (view.sh runs chromium at nice
    # 19): the nodes keep theirs, and the browser shares a core with the load.
    burner = subprocess.Popen(["nice", "-n", "19", sys.executable, "-c", "while True: pass"])
    try:
        with NodeProcess("gear_node") as gear, NodeProcess("diagnostics_node") as diag, \
                Logged("foxglove_node", "--ros-args", "-p", "port:=0") as fox:
            port = fox.port()
            env = {**ros_env(), "PY": sys.executable, "HOME": os.environ.get("HOME", "/root")}
            for _ in range(2):
                res = subprocess.run(["bash", str(VIEW), "--ws", f"ws://127.0.0.1:{port}",
                                      "--layout", str(LAYOUT), "--out", str(tmp_path),
                                      "--wait", "30", "--shots", "1"], env=env, cwd=ROOT,
                                     capture_output=True, text=True, timeout=480)
                assert res.returncode == 0, res.stderr
                # view.sh starts the app's web server at nice 19 and navigates a second
                # later: under this load the server was sometimes not listening yet, and
                # chromium showed its own error page. That, and only that, is tried again.
                shown = json.loads((tmp_path / "gear_sim_lichtblick-1-panels.json").read_text())
                if not str(shown.get("url", "")).startswith("chrome-error://"):
                    break
            for proc in (fox, diag, gear):
                assert proc.stop()[0] == 0
    finally:
        burner.kill()
        burner.wait()
    console = (tmp_path / "gear_sim_lichtblick-console.log").read_text()
    snacks = [ln for ln in console.splitlines() if "[snackbar]" in ln]
    assert not any("not a valid layout" in s for s in snacks), snacks
    last = tmp_path / "gear_sim_lichtblick-1.png"
    panels = json.loads((tmp_path / "gear_sim_lichtblick-1-panels.json").read_text())["panels"]
    tiles = [p for p in panels if p["rect"][2] < 900]   # the mosaic's tiles, not the sidebar
    texts = [p["text"] for p in tiles]
    assert not any("Unknown panel type" in t for t in texts), texts
    layout = json.loads(LAYOUT.read_text())
    # every plot shows its own title, not its type's name ("Plot" on every one; the
    # diagnostics and raw-message panels show their filter and topic in their toolbars)
    plot_titles = tuple(c["lichtblickPanelTitle"] for k, c in layout["configById"].items()
                        if k.startswith("Plot!"))
    for title in plot_titles:
        assert any(t.startswith(title) for t in texts), (title, texts)
    plots = [p for p in tiles if p["text"].startswith(plot_titles)]
    assert len(plots) == len(plot_titles), texts
    for p in plots:
        legend = len(p["text"].split("\n")) - 1
        got = coloured_pixels(last, p["rect"])
        assert got > DRAWN + PER_LEGEND_CHIP * legend, (p["text"], p["rect"], got)
    assert any("diagnostics_node: gearbox" in t for t in texts), texts
    assert any("/gear_node.ra1" in t or "Parameter" in t for t in texts), texts
