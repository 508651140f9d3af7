"""Scenarios: a YAML timeline of steps and ramps of schema parameters, faults included.

    seed: 1
    initial: {input_speed_rpm: 3000}
    events:
      - {at_s: 10, set: {crack1_tooth: 7, crack1_severity: 0.05}}
      - {at_s: 10, over_s: 40, ramp: {crack1_severity: 0.4}}   # linear from the value in force

Times are seconds of simulated time. A ramp of speed or torque uses the
integrator's own ramp (exact mesh phase through it); a ramp of anything else moves
in steps every TICK_S. Every change happens at a sample index fixed by the file
and the sample rate alone, so the same file and seed give the same samples live
and offline, however the run is cut into blocks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from gear_sim_ros.errors import ParameterError
from gear_sim_ros.model.schema import ParamValue, resolve, spec

TICK_S = 0.01            # ramps of other parameters move in steps this often
NATIVE_RAMPS = ("omega_h", "input_speed_rpm", "fm", "input_torque_nm")
_EVENT_KEYS = {"at_s", "over_s", "set", "ramp", "label"}


class ScenarioError(ParameterError):
    """A scenario file that cannot be run: names the file, the line and the field."""


@dataclass(frozen=True)
class Event:
    """One step (``over_s`` 0, ``set``) or ramp (``ramp``) of some parameters."""

    at_s: float
    over_s: float
    values: dict[str, ParamValue]
    ramp: bool
    line: int
    label: str


@dataclass(frozen=True)
class Scenario:
    path: str
    seed: int | None
    initial: dict[str, ParamValue]
    events: tuple[Event, ...] = field(default_factory=tuple)

    @classmethod
    def load(cls, path: str | Path) -> Scenario:
        """Read and check a scenario file; ScenarioError names file, line and field."""
        path = Path(path)
        try:
            text = path.read_text()
        except OSError as exc:
            raise ScenarioError(f"{path}: cannot read the scenario: {exc.strerror}") from None
        try:
            root = yaml.compose(text)
            data = yaml.safe_load(text)
        except yaml.MarkedYAMLError as exc:
            line = exc.problem_mark.line + 1 if exc.problem_mark else 0
            raise ScenarioError(f"{path}:{line}: not valid YAML: {exc.problem}") from None
        return cls._from(path, data, root)

    @classmethod
    def _from(cls, path: Path, data: Any, root: Any) -> Scenario:
        def fail(line: int, what: str) -> ScenarioError:
            return ScenarioError(f"{path}:{line}: {what}")

        if not isinstance(data, dict):
            raise fail(1, "a scenario is a mapping with 'events' (and 'seed', 'initial')")
        lines = {k.value: k.start_mark.line + 1 for k, _ in root.value} if root else {}
        unknown = set(data) - {"seed", "initial", "events"}
        if unknown:
            key = sorted(unknown)[0]
            raise fail(lines.get(key, 1), f"unknown field '{key}'; allowed: seed, initial, "
                       "events")
        seed = data.get("seed")
        if seed is not None and (not isinstance(seed, int) or isinstance(seed, bool)
                                 or not 0 <= seed < 2 ** 31):
            raise fail(lines.get("seed", 1), f"seed: {seed!r} is not a whole number in "
                       "[0, 2^31)")
        initial = _params(data.get("initial") or {}, fail, lines.get("initial", 1), "initial")
        events_node = next((v for k, v in root.value if k.value == "events"), None) if root \
            else None
        raw = data.get("events") or []
        if not isinstance(raw, list):
            raise fail(lines.get("events", 1), "events: expected a list of events")
        events = []
        for n, item in enumerate(raw):
            line = events_node.value[n].start_mark.line + 1 if events_node else 1
            events.append(_event(item, fail, line))
        scenario = cls(str(path), seed, initial, tuple(sorted(events, key=lambda e: e.at_s)))
        scenario._check_timeline(fail)
        return scenario

    def _check_timeline(self, fail: Any) -> None:
        """Contradictions between events, and every state of the timeline valid."""
        for a in self.events:
            for b in self.events:
                if a is b or a.line > b.line:
                    continue
                common = set(a.values) & set(b.values)
                if not common:
                    continue
                name = sorted(common)[0]
                a_end, b_end = a.at_s + a.over_s, b.at_s + b.over_s
                same_step = (not a.ramp and not b.ramp and a.at_s == b.at_s
                             and a.values[name] != b.values[name])
                overlap = (a.ramp or b.ramp) and a.at_s < b_end and b.at_s < a_end
                if same_step or overlap:
                    raise fail(b.line, f"'{name}' is set by the event on line {a.line} too "
                               f"({'the same time' if same_step else 'overlapping ramps'}): "
                               "contradictory events")
        values = dict(self.initial)
        try:
            state = resolve(values)
        except ParameterError as exc:
            raise fail(1, f"initial: {exc}") from None
        for e in self.events:
            try:
                state = resolve(e.values, base=state)
            except ParameterError as exc:
                raise fail(e.line, str(exc)) from None

    @property
    def duration_s(self) -> float:
        """When the last event ends."""
        return max((e.at_s + e.over_s for e in self.events), default=0.0)


def _params(raw: Any, fail: Any, line: int, where: str) -> dict[str, ParamValue]:
    if not isinstance(raw, dict):
        raise fail(line, f"{where}: expected a mapping of parameter names to values")
    out = {}
    for name, value in raw.items():
        try:
            out[str(name)] = spec(str(name)).validate(value)
        except ParameterError as exc:
            raise fail(line, f"{where}: {exc}") from None
    return out


def _event(item: Any, fail: Any, line: int) -> Event:
    if not isinstance(item, dict):
        raise fail(line, "an event is a mapping with at_s and set or ramp")
    unknown = set(item) - _EVENT_KEYS
    if unknown:
        raise fail(line, f"unknown field '{sorted(unknown)[0]}' in an event; allowed: "
                   + ", ".join(sorted(_EVENT_KEYS)))
    at = item.get("at_s")
    over = item.get("over_s", 0.0)
    for key, value in (("at_s", at), ("over_s", over)):
        if not isinstance(value, int | float) or isinstance(value, bool) or not (
                math.isfinite(value) and value >= 0):
            raise fail(line, f"{key}: {value!r} is not a number of seconds >= 0")
    if ("set" in item) == ("ramp" in item):
        raise fail(line, "an event has either 'set' (a step) or 'ramp' (with over_s)")
    ramp = "ramp" in item
    if ramp and float(over) <= 0:
        raise fail(line, "ramp: needs over_s > 0 (a ramp of 0 s is a 'set')")
    if not ramp and float(over) > 0:
        raise fail(line, "over_s goes with 'ramp', not with 'set'")
    values = _params(item["ramp" if ramp else "set"], fail, line, "ramp" if ramp else "set")
    if ramp:
        for name in values:
            if spec(name).kind != "float":
                raise fail(line, f"ramp: '{name}' is not a number parameter; step it with 'set'")
    assert isinstance(at, int | float)
    return Event(float(at), float(over), values, ramp, line,
                 str(item.get("label", f"line {line}")))
