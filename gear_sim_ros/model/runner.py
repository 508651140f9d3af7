"""The gearbox run: the integrator, its scenario, and the ground truth of its condition.

    box = GearboxRun(params, Scenario.load("wear.yaml"))
    blk = box.step(400)               # scenario changes applied at their own samples
    for msg in box.pop_conditions():  # what gear/condition publishes: faults, wear, step
        ...

gear_node and ``gear_sim simulate`` both run one, so the same scenario file and seed
give the same samples live and offline.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterator, Mapping
from typing import Any

from gear_sim_ros.model.bearings import active_bearings, shaft_of
from gear_sim_ros.model.integrator import Block, StreamingIntegrator
from gear_sim_ros.model.scenario import NATIVE_RAMPS, TICK_S, Event, Scenario
from gear_sim_ros.model.schema import RANGES, ParamValue, resolve, with_preset
from gear_sim_ros.model.shaft_forces import active_shaft_faults
from gear_sim_ros.model.stages import BEARINGS, MAX_STAGES, gear_faults, stage_key

CONDITION_INTERVAL_S = 1.0   # a ramping severity or wear is reported at least this often
# The wear in the ground truth: every stage's flanks (a train's later stages too), the bearings.
WEAR = ("ra1", "ra2", "d1", "d2", *(stage_key(s, k) for s in range(2, MAX_STAGES + 1)
                                    for k in ("ra1", "ra2", "d1", "d2")),
        *(f"bearing{b}_wear_n" for b in BEARINGS))
Change = tuple[int, int, dict[str, ParamValue], float, str]  # sample, order, values, ramp, label


def _stage_of(name: str) -> int:
    """The stage a parameter belongs to: stage<s>_... is s, a bearing's the stage that
    carries its shaft (bearing3_* is stage 2's), any other 1."""
    head = name.split("_", 1)[0]
    if head.startswith("bearing"):
        return max(1, shaft_of(head[7:]) - 1)
    return int(head[5:]) if head.startswith("stage") and head[5:].isdigit() else 1


def _in_train(name: str, stages: int) -> bool:
    """A wear parameter the train has: a bearing's on one of its shafts, a flank's on one of
    its stages (a machine without a mesh has its bearings' only)."""
    head = name.split("_", 1)[0]
    if head.startswith("bearing"):
        return shaft_of(head[7:]) <= stages + 1
    return _stage_of(name) <= stages


class GearboxRun:
    """Steps the integrator, applying the scenario's changes at their sample indices."""

    def __init__(self, params: Mapping[str, Any] | None = None,
                 scenario: Scenario | None = None, sensors: bool = True) -> None:
        base = resolve(params)
        if scenario is not None:  # the scenario's start over the given values (pairs follow)
            start = with_preset(scenario.initial)   # a preset is its gearbox, at start
            if scenario.seed is not None:
                start["noise_seed"] = scenario.seed
            base = resolve(start, base=base)
        self.integ = StreamingIntegrator(base, sensors=sensors)
        self.scenario = scenario
        self.fs = self.integ.fs
        self.offset = 0                    # samples the scenario clock was paused for
        self.paused = False
        self.step_label = "start" if scenario is not None else "live"
        self.onsets: dict[tuple[str, int | str, int], float] = {}
        self._pending: list[dict[str, Any]] = []
        self._last_report = -math.inf
        self._plan = self._changes() if scenario is not None else iter(())
        self._next: Change | None = next(self._plan, None)
        self._report(0.0, force=True)

    @property
    def params(self) -> dict[str, ParamValue]:
        return self.integ.params

    def set_params(self, values: Mapping[str, Any], ramp_s: float | None = None,
                   label: str = "live") -> None:
        """A change from outside the scenario (a live parameter set)."""
        self.integ.set_params(values, ramp_s)
        self.step_label = label
        self._report(self.integ.sample_index / self.fs, force=True)

    def step(self, n: int) -> Block:
        """The next n samples, with every scenario change at its own sample index."""
        blocks = []
        remaining = n
        while remaining > 0:
            k = self.integ.sample_index
            due = self._due()
            if due is not None and due <= k:
                self._apply(k)
                continue
            count = remaining if due is None else min(remaining, due - k)
            blk = self.integ.step(count)
            blocks.append(blk)
            remaining -= len(blk)
            if self.paused:
                self.offset += len(blk)
            if not blk.finite:
                break
        return blocks[0] if len(blocks) == 1 else Block.concatenate(blocks) if blocks else (
            self.integ.step(0))

    def pop_conditions(self) -> list[dict[str, Any]]:
        """Condition messages produced since the last call, oldest first."""
        out, self._pending = self._pending, []
        return out

    def condition(self, time_s: float) -> dict[str, Any]:
        """The ground truth in force: active faults with their onset, wear, the step."""
        v = self.integ.params
        faults = []
        for f in gear_faults(v, RANGES):    # every stage's gears, stage 1 first
            key = (stage_key(f["stage"], f["type"]), f["gear"], f["tooth"])
            faults.append({**f, "onset_s": self.onsets.setdefault(key, time_s)})
        live = {(stage_key(f["stage"], f["type"]), f["gear"], f["tooth"]) for f in faults}
        bearing_faults = []
        for f in active_bearings(v):
            key = (f"bearing_{f['type']}", f["bearing"], 0)
            bearing_faults.append({**f, "onset_s": self.onsets.setdefault(key, time_s)})
            live.add(key)
        shaft_faults = []
        for f in active_shaft_faults(v, int(v["stages"]) + 1):
            key = _shaft_key(f)
            shaft_faults.append({**f, "onset_s": self.onsets.setdefault(key, time_s)})
            live.add(key)
        for key in [k for k in self.onsets if k not in live]:
            del self.onsets[key]          # healed (set back to 0): a later onset is new
        return {"time_s": time_s, "faults": faults, "bearing_faults": bearing_faults,
                "shaft_faults": shaft_faults,
                "wear": {k: float(v[k]) for k in WEAR if _in_train(k, int(v["stages"]))},
                "operating": {"input_speed_rpm": float(v["input_speed_rpm"]),
                              "input_torque_nm": float(v["input_torque_nm"])},
                "scenario": self.scenario.path if self.scenario else "",
                "scenario_step": self.step_label}

    # Scenario plumbing.
    def _due(self) -> int | None:
        if self._next is None or self.paused:
            return None
        return self._next[0] + self.offset

    def _apply(self, k: int) -> None:
        """Every change due at sample k (in file order), then report the condition."""
        merged: dict[str, ParamValue] = {}
        ramps: dict[str, ParamValue] = {}
        ramp_s = 0.0
        stepped = False
        while self._next is not None and self._next[0] + self.offset <= k:
            _, _, values, over, label = self._next
            if over > 0:
                ramps.update(values)
                ramp_s = over
            else:
                merged.update(values)
            if label:
                self.step_label, stepped = label, True
            self._next = next(self._plan, None)
        before = self._fault_keys()
        if merged:
            self.integ.set_params(merged, ramp_s=0.0)
        if ramps:
            self.integ.set_params(ramps, ramp_s=ramp_s)
        # A fault that appears or heals is reported at its sample, not a tick later.
        self._report(k / self.fs, force=stepped or self._fault_keys() != before)

    def _fault_keys(self) -> set[tuple[str, int, int]]:
        v = self.integ.params
        return ({(stage_key(f["stage"], f["type"]), f["gear"], f["tooth"])
                 for f in gear_faults(v, RANGES)}
                | {(f"bearing_{f['type']}", f["bearing"], 0) for f in active_bearings(v)}
                | {_shaft_key(f) for f in active_shaft_faults(v, int(v["stages"]) + 1)})

    def _report(self, time_s: float, force: bool) -> None:
        if force or time_s - self._last_report >= CONDITION_INTERVAL_S:
            self._pending.append(self.condition(time_s))
            self._last_report = time_s

    def _changes(self) -> Iterator[Change]:
        """Every change of the scenario, lazily, in sample order (constant memory)."""
        assert self.scenario is not None
        state = resolve(dict(self.integ.params))
        streams = []
        for order, e in enumerate(sorted(self.scenario.events, key=lambda e: (e.at_s, e.ramp))):
            streams.append(self._event_changes(e, order, state))
            state = resolve(e.values, base=state)
        return heapq.merge(*streams, key=lambda c: (c[0], c[1]))

    def _event_changes(self, e: Event, order: int,
                       state: Mapping[str, ParamValue]) -> Iterator[Change]:
        k0 = round(e.at_s * self.fs)
        if not e.ramp:
            return iter([(k0, order, dict(e.values), 0.0, e.label)])
        native = {k: v for k, v in e.values.items() if k in NATIVE_RAMPS}
        other = {k: v for k, v in e.values.items() if k not in NATIVE_RAMPS}
        start = {k: float(state[k]) for k in other}
        k_end = round((e.at_s + e.over_s) * self.fs)
        tick = max(1, round(TICK_S * self.fs))

        def gen() -> Iterator[Change]:
            if native:
                yield (k0, order, native, e.over_s, e.label)
            elif other:
                yield (k0, order, {}, 0.0, e.label)
            if not other:
                return
            k = k0 + tick
            while k < k_end:
                x = (k - k0) / (k_end - k0)
                yield (k, order, {n: start[n] + (float(t) - start[n]) * x
                                  for n, t in other.items()}, 0.0, "")
                k += tick
            yield (k_end, order, dict(other), 0.0, f"{e.label} (end of ramp)")
        return gen()


def _shaft_key(f: dict[str, Any]) -> tuple[str, int, int]:
    """A shaft fault's onset key: its type, where it sits (a bearing's looseness by the
    bearing's place in the train) and 0."""
    where = f.get("bearing", "")
    place = 2 * int(f["shaft"]) + (1 if str(where).endswith("b") else 0) if where else int(
        f["shaft"])
    return (f"shaft_{f['type']}", place, 0)
