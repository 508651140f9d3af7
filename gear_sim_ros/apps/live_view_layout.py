"""The live view of one gearbox, described once, in the Foxglove and the Lichtblick form.

    gear_sim layout -o docs/foxglove/gear_sim.json           # the shipped layout (Foxglove)
    gear_sim layout --format lichtblick -o docs/foxglove/gear_sim_lichtblick.json
    gear_sim layout --namespace /box1 -o box1.json           # a gearbox in a namespace

It reads only topics that both foxglove_node and a recording made by recorder_node carry,
and none faster than gear_node's live_view_rate_hz (10 messages/s by default, a browser on
a modest machine keeps up): scope views of the last input-shaft revolution of the casing
accelerometer, the DTE and the mesh force; the spectrum of p', the casing spectrum (every
stage's mesh harmonics marked) and the Poincaré map as XY plots (diagnostics_node, 10 Hz);
the slow quantities against simulation time (shaft speed, the
RMS of acceleration and DTE over the last revolution); the condition indicators,
/diagnostics and the Parameters panel. The 1 kHz plot streams stay for whoever subscribes.
"""

from __future__ import annotations

from typing import Any

import foxglove.layouts as fl

from gear_sim_ros.io.layout import CONDITION_TOPIC
from gear_sim_ros.io.stamped import (
    CASING_SPECTRUM_MARKS_TOPIC,
    CASING_SPECTRUM_XY_TOPIC,
    INDICATOR_TREND_TOPICS,
    POINCARE_XY_TOPIC,
    SCOPE_TOPICS,
    SPECTRUM_MARKS_TOPIC,
    SPECTRUM_XY_TOPIC,
    SUMMARY,
    SUMMARY_TOPIC,
    TREND_NAMES,
)

TREND_WINDOW_S = 30.0   # the sliding window of the slow time plots, simulated seconds
TREND_INDICATOR = "fm4"  # the indicator the trend panel shows with its thresholds
GREEN, ORANGE, RED = "#2ca02c", "#ff7f0e", "#d62728"   # limits: the zones' colours


def topic(namespace: str, name: str) -> str:
    ns = "/" + namespace.strip("/")
    return f"{ns.rstrip('/')}/{name}"


def _summary(namespace: str, key: str) -> str:
    return f"{topic(namespace, SUMMARY_TOPIC)}.position[{SUMMARY.index(key)}]"


def _trend(namespace: str, shaft: int, name: str) -> str:
    return f"{topic(namespace, INDICATOR_TREND_TOPICS[shaft])}.position[{TREND_NAMES.index(name)}]"


# The legend of a plot sits in a column beside it (legendDisplay "left"), off the data; a
# plot of one series has it collapsed to its toggle there (its title names the series),
# where a floating legend's toggle would sit on the data. Lichtblick sizes that column (or
# the row of legendDisplay "top") by the config's sidebarDimension, 240 px unless set:
# wider than the side tiles, which left their plots nothing to draw in. So each column is
# as wide as its longest label needs: 8.5 px a character of the legend's 12-px
# monospace font and 80 px for the colour chip, the gaps and the value column Lichtblick
# keeps beside the label (measured on its screenshots: at 28 px, "FM4" showed as "F";
# at 64 px and 7.5 px a character, "ERROR" as "ERRO").
LEGEND_CHAR_PX = 8.5
LEGEND_CHIP_PX = 80.0


def _legend(labels: list[str]) -> dict[str, Any]:
    """The legend settings of a plot of these series."""
    if len(labels) < 2:
        return {"show_legend": False, "legend_display": "left"}
    return {"show_legend": True, "legend_display": "left",
            "sidebar_dimension": LEGEND_CHIP_PX + LEGEND_CHAR_PX * max(map(len, labels))}


# (label, colour) of a limit drawn dashed beside its indicator: the zones' colours.
Limit = tuple[str, str]


def _time_plot(title: str, series: list[tuple[str, str]], y_label: str,
               limits: list[tuple[str, Limit]] | None = None) -> fl.PlotPanel:
    """``limits``: (path, (label, colour)) of thresholds drawn as dashed lines."""
    paths = [fl.PlotSeries(value=path, label=label, timestamp_method="headerStamp")
             for path, label in series]
    paths += [fl.PlotSeries(value=path, label=label, color=colour, line_style="dashed",
                            timestamp_method="headerStamp")
              for path, (label, colour) in (limits or [])]
    return fl.PlotPanel(title=title, config=fl.PlotConfig(
        paths=paths,
        x_axis_val="timestamp", time_window_mode="sliding", following_view_width=TREND_WINDOW_S,
        is_synced=True, x_axis_label="simulation time (s)", y_axis_label=y_label,
        **_legend([p.label or "" for p in paths])))


def _xy_plot(title: str, xy_topic: str, x_label: str, y_label: str, line: bool,
             marks: tuple[str, str] | None = None) -> fl.PlotPanel:
    """``marks``: (topic, label) of a marker series on the same x (drawn as points)."""
    points = f"{xy_topic}.polygon.points[:]"
    series = [fl.PlotSeries(value=f"{points}.y", label=y_label, show_line=line,
                            x_value_path=f"{points}.x")]
    if marks is not None:
        mpoints = f"{marks[0]}.polygon.points[:]"
        series.append(fl.PlotSeries(value=f"{mpoints}.y", label=marks[1], show_line=False,
                                    x_value_path=f"{mpoints}.x"))
    return fl.PlotPanel(title=title, config=fl.PlotConfig(
        paths=series,
        x_axis_val="custom", time_range="latest",
        x_axis_path=fl.PlotXAxisPath(value=f"{points}.x"),
        x_axis_label=x_label, y_axis_label=y_label,
        **_legend([p.label or "" for p in series])))


def _scope(ns: str, key: str, title: str, unit: str) -> fl.SplitItem:
    return fl.SplitItem(content=_xy_plot(title, topic(ns, SCOPE_TOPICS[key]),
                                         "time in the last input-shaft revolution (ms)", unit,
                                         line=True))


def build(namespace: str = "/") -> fl.Layout:
    """The layout for the gearbox in ``namespace``."""
    ns = namespace
    signals = fl.SplitContainer(direction="column", items=[
        _scope(ns, "acceleration", "Casing accelerometer, last revolution", "m/s^2"),
        _scope(ns, "dte", "Dynamic transmission error, last revolution", "um"),
        _scope(ns, "mesh_force", "Mesh force, last revolution", "N"),
    ])
    maps = fl.SplitContainer(direction="column", items=[
        fl.SplitItem(content=_xy_plot("Spectrum of p'", topic(ns, SPECTRUM_XY_TOPIC),
                                      "frequency (Hz)", "amplitude", line=True,
                                      marks=(topic(ns, SPECTRUM_MARKS_TOPIC),
                                             "mesh harmonics"))),
        fl.SplitItem(content=_xy_plot("Casing spectrum", topic(ns, CASING_SPECTRUM_XY_TOPIC),
                                      "frequency (Hz)", "m/s^2", line=True,
                                      marks=(topic(ns, CASING_SPECTRUM_MARKS_TOPIC),
                                             "mesh, sideband"))),
        fl.SplitItem(content=_xy_plot("Poincaré map", topic(ns, POINCARE_XY_TOPIC), "p'",
                                      "dp'/dtau", line=False)),
        fl.SplitItem(content=_time_plot(
            "Input shaft speed", [(_summary(ns, "shaft1_speed_rpm"), "input shaft")], "rpm")),
        fl.SplitItem(content=_time_plot(
            "Vibration level (m/s^2, um), last revolution",
            [(_summary(ns, "acceleration_rms"), "accel RMS"),
             (_summary(ns, "dte_rms_um"), "DTE RMS")], "m/s^2; um")),
    ])
    side = fl.SplitContainer(direction="column", items=[
        fl.SplitItem(content=fl.DiagnosticsSummaryPanel(
            title="Diagnostics", config=fl.DiagnosticsSummaryConfig(
                topic_to_render="/diagnostics", sort_by_level=True))),
        fl.SplitItem(content=_time_plot(
            f"Shaft 1 {TREND_INDICATOR.upper()} and its thresholds",
            [(_trend(ns, 1, TREND_INDICATOR), TREND_INDICATOR.upper())], "",
            [(_trend(ns, 1, f"{TREND_INDICATOR}_warn"), ("WARN", ORANGE)),
             (_trend(ns, 1, f"{TREND_INDICATOR}_error"), ("ERROR", RED))])),
        fl.SplitItem(content=_time_plot(
            "Shaft 1 ISO 20816-3 velocity, 10-1000 Hz, and its zones",
            [(_trend(ns, 1, "velocity_rms_mm_s"), "RMS")], "mm/s",
            [(_trend(ns, 1, "iso_zone_ab_mm_s"), ("A/B", GREEN)),
             (_trend(ns, 1, "iso_zone_bc_mm_s"), ("B/C", ORANGE)),
             (_trend(ns, 1, "iso_zone_cd_mm_s"), ("C/D", RED))])),
        fl.SplitItem(content=fl.RawMessagesPanel(
            title="Ground truth (gear/condition)",
            config=fl.RawMessagesConfig(topic_path=topic(ns, CONDITION_TOPIC)))),
        fl.SplitItem(content=fl.ParametersPanel(title="gear_node parameters")),
    ])
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=2, content=signals),
        fl.SplitItem(proportion=2, content=maps),
        fl.SplitItem(proportion=1, content=side),
    ]))


def to_json(namespace: str = "/") -> str:
    import json

    return json.dumps(json.loads(build(namespace).to_json()), indent=2) + "\n"


# Lichtblick (v1.28, the open-source continuation of Foxglove Studio) imports layouts in
# the Studio form: {configById, globalVariables, userNodes, playbackConfig, layout}, panels
# keyed "Type!id", binary splits. It refuses the SDK's {"version", "content"} form, names
# the diagnostics panel DiagnosticSummary, draws only series with "enabled": true, and
# plots the latest message's arrays against each other in "currentCustom" mode.
LICHTBLICK_PANEL_TYPES = {"DiagnosticsSummary": "DiagnosticSummary"}


def to_lichtblick(namespace: str = "/") -> dict[str, Any]:
    """The same layout as build(namespace), in the form Lichtblick imports."""
    import json

    tree = json.loads(build(namespace).to_json())["content"]
    config_by_id: dict[str, Any] = {}

    def panel(node: dict[str, Any]) -> str:
        kind = LICHTBLICK_PANEL_TYPES.get(node["panelType"], node["panelType"])
        config = dict(node.get("config", {}))
        if node.get("title"):   # Lichtblick reads its own key (else every plot is "Plot")
            config["foxglovePanelTitle"] = config["lichtblickPanelTitle"] = node["title"]
        if kind == "Plot":
            config["paths"] = [{**p, "enabled": True} for p in config.get("paths", [])]
            if config.get("xAxisVal") == "custom":
                config["xAxisVal"] = "currentCustom"
        key = f"{kind}!{len(config_by_id) + 1:x}gear"
        config_by_id[key] = config
        return key

    def split(items: list[dict[str, Any]], direction: str) -> Any:
        first, rest = items[0], items[1:]
        head = convert(first["content"])
        if not rest:
            return head
        weights = [float(i.get("proportion", 1.0)) for i in items]
        return {"direction": direction, "first": head, "second": split(rest, direction),
                "splitPercentage": round(100.0 * weights[0] / sum(weights), 3)}

    def convert(node: dict[str, Any]) -> Any:
        if node["type"] == "split":
            return split(node["items"], node["direction"])
        return panel(node)

    layout = convert(tree)
    return {"configById": config_by_id, "globalVariables": {}, "userNodes": {},
            "playbackConfig": {"speed": 1.0}, "layout": layout}


def to_lichtblick_json(namespace: str = "/") -> str:
    import json

    return json.dumps(to_lichtblick(namespace), indent=2) + "\n"
