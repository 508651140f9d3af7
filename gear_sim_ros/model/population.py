"""Populations of gearboxes: a YAML spec of distributions, and each unit's own scenario.

    units: 20
    seed: 7
    duration_s: 2.0
    channels: [acceleration, tacho]          # topics kept (default: CHANNELS_DEFAULT)
    parameters:                              # build scatter and fixed settings
      input_speed_rpm: {uniform: [1500, 3000]}
      ra1: {normal: [0.8, 0.1]}
      zeta: {value: 0.08}
      crack1_severity: {choice: [0.0, 0.2, 0.4]}
    faults:                                  # fault histories (templates)
      - {fault: crack1, probability: 0.5, tooth: {integer: [0, 15]},
         onset_s: {uniform: [0.5, 1.5]}, initial: {uniform: [0.02, 0.05]},
         rate_per_s: {uniform: [0.0, 0.1]}}
      - {fault: bearing1_outer, probability: 0.3, onset_s: {uniform: [0.5, 1.5]},
         initial: {uniform: [0.01, 0.02]}, rate_per_s: {value: 0.0}}   # no tooth
    operating:                               # speed and load schedule: scenario events
      - {at_s: {uniform: [0.5, 1.0]}, over_s: 0.5, ramp: {input_speed_rpm: {uniform: [2500, 3500]}}}

A distribution is one of {value: x}, {uniform: [lo, hi]}, {integer: [lo, hi]} (both
ends included), {normal: [mean, sd]}, {lognormal: [mu, sigma]} (of the logarithm),
{choice: [a, b, ...]} (optional weights: [...]), with an optional clip: [lo, hi]. A
normal or log-normal is accepted without a clip only when mean +- 6 sd lies inside the
parameter's range (values beyond are clipped to the range); otherwise a clip inside
the range is required. Unit k draws from numpy's PCG64 seeded with (seed, k) alone,
in the order of the file, so a unit is the same on any worker and by itself.
configure_by defaults to physical (the gearbox in units).

Each unit becomes a scenario file (gear_sim_ros/model/scenario.py): its drawn
parameters as ``initial``, each fault that occurs as a step at its onset and a ramp
at its growth rate to the end, the operating events as drawn.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from gear_sim_ros.errors import ParameterError
from gear_sim_ros.model.bearings import FAULT_KINDS
from gear_sim_ros.model.faults import SEVERITY
from gear_sim_ros.model.scenario import Scenario, ScenarioError
from gear_sim_ros.model.schema import ParamSpec, ParamValue, defaults, spec
from gear_sim_ros.model.stages import (
    BEARINGS,
    FAULT_TEMPLATES,
    MAX_STAGES,
    fault_template,
    stage_key,
)

DISTRIBUTIONS = ("value", "uniform", "integer", "normal", "lognormal", "choice")
CHANNELS = ("p", "velocity", "mesh_force", "backlash", "dte_um", "mesh_force_n",
            "shaft1_angle", "shaft2_angle", "shaft1_speed", "shaft2_speed", "tacho",
            "acceleration", "acceleration2")
CHANNELS_DEFAULT = ("acceleration", "tacho", "dte_um", "shaft1_speed")
SIX_SD = 6.0
# libyaml's emitter and parser where PyYAML has them: the same text and data, several
# times faster (a data set's unit wrote and read its scenario in an eighth of its time)
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_TOP = {"units", "seed", "duration_s", "channels", "parameters", "faults", "operating"}
_FAULT_KEYS = {"fault", "probability", "tooth", "onset_s", "initial", "rate_per_s", "max"}


class PopulationError(ParameterError):
    """A population spec that cannot run: names the file, the field and the reason."""


@dataclass(frozen=True)
class Distribution:
    kind: str
    args: tuple[Any, ...]
    weights: tuple[float, ...] | None = None
    clip: tuple[float, float] | None = None

    def draw(self, rng: np.random.Generator) -> Any:
        if self.kind == "value":
            return self.args[0]
        if self.kind == "uniform":
            x: Any = float(rng.uniform(self.args[0], self.args[1]))
        elif self.kind == "integer":
            x = int(rng.integers(self.args[0], self.args[1], endpoint=True))
        elif self.kind == "normal":
            x = float(rng.normal(self.args[0], self.args[1]))
        elif self.kind == "lognormal":
            x = float(rng.lognormal(self.args[0], self.args[1]))
        else:
            p = None if self.weights is None else np.asarray(self.weights) / sum(self.weights)
            x = self.args[int(rng.choice(len(self.args), p=p))]
        if self.clip is not None and isinstance(x, float):
            x = min(max(x, self.clip[0]), self.clip[1])
        return x

    def support(self) -> tuple[float, float] | None:
        """Where draws fall (the 6 sd rule for the unbounded ones); None for choices."""
        a = self.args
        if self.kind in ("uniform", "integer"):
            lo, hi = float(a[0]), float(a[1])
        elif self.kind == "normal":
            lo, hi = a[0] - SIX_SD * a[1], a[0] + SIX_SD * a[1]
        elif self.kind == "lognormal":
            lo, hi = math.exp(a[0] - SIX_SD * a[1]), math.exp(a[0] + SIX_SD * a[1])
        else:
            return None
        if self.clip is not None:
            lo, hi = max(lo, self.clip[0]), min(hi, self.clip[1])
        return lo, hi


BEARING_TEMPLATES = tuple(f"bearing{b}_{k}" for b in BEARINGS for k in FAULT_KINDS)
# the shaft-rate faults (model/shaft_forces.py), each with the parameter that sizes it
SHAFT_TEMPLATES = {
    **{f"shaft{k}_unbalance": f"shaft{k}_unbalance_gmm" for k in range(1, MAX_STAGES + 2)},
    **{f"shaft{k}_bent": f"shaft{k}_bow_um" for k in range(1, MAX_STAGES + 2)},
    **{f"coupling{k}_misalignment": f"coupling{k}_offset_mm" for k in range(1, MAX_STAGES + 2)},
    **{f"bearing{b}_looseness": f"bearing{b}_looseness" for b in BEARINGS}}


def severity_of(fault: str) -> str:
    """The severity parameter of a template's fault: crack1 -> crack1_severity,
    stage2_chip1 -> stage2_chip1_fraction, a bearing's (bearing1_outer) ->
    bearing1_impulse_ns."""
    if fault in BEARING_TEMPLATES:
        return f"{fault.split('_')[0]}_impulse_ns"
    if fault in SHAFT_TEMPLATES:
        return SHAFT_TEMPLATES[fault]
    where = fault_template(fault)
    assert where is not None, fault
    return f"{fault}_{SEVERITY[where[1]]}"


def fault_step(fault: str, tooth: int, severity: float) -> dict[str, ParamValue]:
    """The parameters a template's fault sets at its onset."""
    if fault in BEARING_TEMPLATES:
        bearing, kind = fault.split("_")
        return {f"{bearing}_fault": kind, f"{bearing}_impulse_ns": severity}
    if fault in SHAFT_TEMPLATES:
        return {SHAFT_TEMPLATES[fault]: severity}
    return {f"{fault}_tooth": tooth, severity_of(fault): severity}


@dataclass(frozen=True)
class FaultTemplate:
    fault: str                 # kind + gear (crack1), or bearing + kind (bearing1_outer)
    probability: float
    tooth: Distribution
    onset_s: Distribution
    initial: Distribution      # severity at onset, in the severity parameter's unit
    rate_per_s: Distribution   # growth of the severity per second after the onset
    maximum: float             # the growth stops here (the parameter's maximum by default)

    @property
    def severity_name(self) -> str:
        return severity_of(self.fault)


@dataclass(frozen=True)
class Population:
    path: str
    units: int
    seed: int
    duration_s: float
    channels: tuple[str, ...]
    parameters: dict[str, Distribution]
    faults: tuple[FaultTemplate, ...] = ()
    operating: tuple[dict[str, Any], ...] = ()
    text: str = field(default="", repr=False)

    @classmethod
    def load(cls, path: str | Path) -> Population:
        path = Path(path)
        try:
            text = path.read_text()
        except OSError as exc:
            raise PopulationError(f"{path}: cannot read the spec: {exc.strerror}") from None
        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise PopulationError(f"{path}: not valid YAML: {exc}") from None
        pop = cls._parse(path, data, text)
        for k in range(pop.units):          # every unit's scenario valid before any runs
            pop.scenario(k)
        return pop

    @classmethod
    def from_text(cls, path: str, text: str) -> Population:
        """A spec from its text (a data set's manifest keeps it), named ``path``; its
        units' scenarios are not checked (load does that)."""
        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise PopulationError(f"{path}: not valid YAML: {exc}") from None
        return cls._parse(Path(path), data, text)

    @classmethod
    def _parse(cls, path: Path, data: Any, text: str) -> Population:
        def fail(where: str, what: str) -> PopulationError:
            return PopulationError(f"{path}: {where}: {what}")

        if not isinstance(data, dict):
            raise fail("top level", "a spec is a mapping with units, seed, duration_s, "
                       "parameters (and channels, faults, operating)")
        unknown = set(data) - _TOP
        if unknown:
            raise fail(sorted(unknown)[0], "unknown field; allowed: " + ", ".join(sorted(_TOP)))
        for key in ("units", "seed", "duration_s"):
            if key not in data:
                raise fail(key, "missing")
        units, seed, duration = data["units"], data["seed"], data["duration_s"]
        if not _whole(units) or units < 1:
            raise fail("units", f"{units!r} is not a whole number >= 1")
        if not _whole(seed) or not 0 <= seed < 2 ** 63:
            raise fail("seed", f"{seed!r} is not a whole number >= 0")
        if not _number(duration) or not duration > 0:
            raise fail("duration_s", f"{duration!r} is not a number of seconds > 0")
        channels = data.get("channels", list(CHANNELS_DEFAULT))
        if not isinstance(channels, list) or not channels or any(
                c not in CHANNELS for c in channels):
            bad = next((c for c in channels if c not in CHANNELS), channels) if isinstance(
                channels, list) and channels else channels
            raise fail("channels", f"{bad!r}: expected a list of " + ", ".join(CHANNELS))
        raw = data.get("parameters") or {}
        if not isinstance(raw, dict):
            raise fail("parameters", "expected a mapping of parameter names to distributions")
        params = {str(n): _distribution(d, spec_or_fail(str(n), fail), fail, f"parameters.{n}")
                  for n, d in raw.items()}
        faults = tuple(_fault(f, i, fail) for i, f in enumerate(data.get("faults") or []))
        for i, f in enumerate(faults):      # a tooth every unit's gear has
            if f.fault in BEARING_TEMPLATES or f.fault in SHAFT_TEMPLATES:
                continue
            where = fault_template(f.fault)
            assert where is not None
            stage, _, gear = where
            name = stage_key(stage, f"teeth{gear}")
            teeth = params.get(name)
            fewest = int(spec(name).default) if teeth is None else int(_low(teeth))
            if _high(f.tooth) >= fewest:
                raise fail(f"faults[{i}].tooth", f"can draw tooth {_high(f.tooth):g}, but "
                           f"{name} is {fewest} (teeth 0 .. {fewest - 1})")
        ops = data.get("operating") or []
        if not isinstance(ops, list):
            raise fail("operating", "expected a list of events")
        operating = tuple(_operating(e, i, fail) for i, e in enumerate(ops))
        return cls(str(path), int(units), int(seed), float(duration), tuple(channels), params,
                   faults, operating, text)

    # -- one unit ------------------------------------------------------------------------
    def draw(self, unit: int) -> dict[str, Any]:
        """Unit ``unit``'s draws: parameters, fault history and operating events."""
        rng = np.random.default_rng([self.seed, unit])
        params: dict[str, ParamValue] = {"configure_by": "physical"}
        for name, dist in self.parameters.items():
            params[name] = _in_range(spec(name), dist.draw(rng))
        if "noise_seed" not in self.parameters:
            params["noise_seed"] = int(rng.integers(0, 2 ** 31 - 1))
        history = []
        for f in self.faults:
            occurs = bool(rng.random() < f.probability)
            drawn = {"fault": f.fault, "occurs": occurs, "tooth": int(f.tooth.draw(rng)),
                     "onset_s": float(f.onset_s.draw(rng)), "initial": float(f.initial.draw(rng)),
                     "rate_per_s": float(f.rate_per_s.draw(rng)), "max": f.maximum}
            history.append(drawn)
        events = []
        for e in self.operating:
            at = float(e["at_s"].draw(rng)) if isinstance(e["at_s"], Distribution) else e["at_s"]
            values = {n: _in_range(spec(n), d.draw(rng)) for n, d in e["values"].items()}
            events.append({"at_s": at, "over_s": e["over_s"], "ramp": e["ramp"],
                           "values": values, "label": e["label"]})
        return {"unit": unit, "seed": [self.seed, unit], "parameters": params,
                "faults": history, "operating": events}

    def scenario_text(self, unit: int) -> str:
        """Unit ``unit`` as a scenario file: `gear_sim simulate --scenario` runs it alone."""
        d = self.draw(unit)
        events: list[dict[str, Any]] = []
        for f in d["faults"]:
            if not f["occurs"] or f["onset_s"] >= self.duration_s:
                continue
            sev = severity_of(f["fault"])
            start = min(f["initial"], f["max"])
            step = fault_step(f["fault"], f["tooth"], start)
            events.append({"at_s": f["onset_s"], "set": step, "label": f"{f['fault']} onset"})
            left = self.duration_s - f["onset_s"]
            end = min(f["max"], start + f["rate_per_s"] * left)
            if end > start and left > 0:
                events.append({"at_s": f["onset_s"], "over_s": left, "ramp": {sev: end},
                               "label": f"{f['fault']} growth"})
        for e in d["operating"]:
            key = "ramp" if e["ramp"] else "set"
            ev: dict[str, Any] = {"at_s": e["at_s"], key: e["values"], "label": e["label"]}
            if e["ramp"]:
                ev["over_s"] = e["over_s"]
            events.append(ev)
        doc = {"seed": int(d["parameters"]["noise_seed"]) % 2 ** 31,
               "initial": d["parameters"], "events": events}
        head = (f"# unit {unit} of {self.path} (seed {self.seed}, unit {unit}): its drawn "
                "parameters, fault history and operating events\n")
        return head + yaml.dump(doc, Dumper=_DUMPER, sort_keys=False)

    def scenario(self, unit: int, text: str | None = None) -> Scenario:
        """Unit ``unit``'s scenario, from its ``scenario_text`` (given, or made here)."""
        text = self.scenario_text(unit) if text is None else text
        try:
            return Scenario._from(Path(f"{self.path} unit {unit}"),
                                  yaml.load(text, Loader=_LOADER),
                                  yaml.compose(text, Loader=_LOADER))
        except ScenarioError as exc:
            raise PopulationError(f"{self.path}: unit {unit} (seed {self.seed}): {exc}") from None


def spec_or_fail(name: str, fail: Any) -> ParamSpec:
    try:
        return spec(name)
    except ParameterError:
        raise fail(f"parameters.{name}", "unknown parameter (gear_sim params lists them)") from None


def defaults_of_gear() -> dict[str, ParamValue]:
    return defaults(["model", "gearbox", "faults", "sensor", "numerics", "pacing"])


def _low(d: Distribution) -> float:
    support = d.support()
    return float(min(d.args)) if support is None or d.kind == "value" else support[0]


def _high(d: Distribution) -> float:
    support = d.support()
    return float(max(d.args)) if support is None or d.kind == "value" else support[1]


def _yaml_numbers(x: Any) -> Any:
    """YAML 1.1 reads 3.8e8 (no sign after the e) as a string: take it as the number."""
    if isinstance(x, list):
        return [_yaml_numbers(v) for v in x]
    if isinstance(x, str):
        try:
            return float(x)
        except ValueError:
            return x
    return x


def _whole(x: Any) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def _in_range(s: ParamSpec, x: Any) -> ParamValue:
    """A draw inside s's range: the 6 sd tails of an accepted normal are clipped to it."""
    if s.kind == "float" and isinstance(x, float) and s.minimum is not None \
            and s.maximum is not None:
        x = min(max(x, s.minimum), s.maximum)
    return s.validate(x)


def _distribution(raw: Any, s: ParamSpec | None, fail: Any, where: str) -> Distribution:
    if not isinstance(raw, dict):
        raise fail(where, "expected a distribution: one of " + ", ".join(
            f"{{{d}: ...}}" for d in DISTRIBUTIONS))
    kinds = [k for k in raw if k in DISTRIBUTIONS]
    extra = set(raw) - set(DISTRIBUTIONS) - {"clip", "weights"}
    if len(kinds) != 1 or extra:
        raise fail(where, "expected exactly one of " + ", ".join(DISTRIBUTIONS)
                   + " (and optionally clip, or weights for choice)")
    kind = kinds[0]
    arg = _yaml_numbers(raw[kind]) if kind != "value" or (s and s.kind != "str") else raw[kind]
    clip = _yaml_numbers(raw.get("clip"))
    if clip is not None and not (isinstance(clip, list) and len(clip) == 2
                                 and all(_number(c) for c in clip) and clip[0] <= clip[1]):
        raise fail(where, f"clip: {clip!r} is not [lo, hi]")
    weights = raw.get("weights")
    if kind == "value":
        args: tuple[Any, ...] = (arg,)
    elif kind == "choice":
        if not isinstance(arg, list) or not arg:
            raise fail(where, "choice: expected a non-empty list of values")
        args = tuple(arg)
        if weights is not None and (not isinstance(weights, list) or len(weights) != len(arg)
                                    or any(not _number(w) or w < 0 for w in weights)
                                    or sum(weights) <= 0):
            raise fail(where, "weights: expected one non-negative number per choice")
    else:
        if not (isinstance(arg, list) and len(arg) == 2 and all(_number(a) for a in arg)):
            raise fail(where, f"{kind}: expected [two numbers], got {arg!r}")
        args = tuple(arg)
        if kind in ("uniform", "integer") and args[0] > args[1]:
            raise fail(where, f"{kind}: low {args[0]} is above high {args[1]}")
        if kind == "integer" and not all(_whole(a) for a in args):
            raise fail(where, "integer: expected [two whole numbers]")
        if kind in ("normal", "lognormal") and args[1] < 0:
            raise fail(where, f"{kind}: the spread {args[1]} is negative")
    dist = Distribution(kind, args, tuple(weights) if weights else None,
                        (float(clip[0]), float(clip[1])) if clip else None)
    if s is not None:
        _check_range(dist, s, fail, where)
    return dist


def _check_range(d: Distribution, s: ParamSpec, fail: Any, where: str) -> None:
    if d.kind in ("value", "choice"):
        for v in d.args:
            try:
                s.validate(v)
            except ParameterError as exc:
                raise fail(where, str(exc)) from None
        return
    if s.kind not in ("float", "int") or (d.kind != "integer" and s.kind == "int"):
        raise fail(where, f"{d.kind} does not suit '{s.name}' ({s.allowed()}); use "
                   + ("integer or choice" if s.kind == "int" else "value or choice"))
    lo, hi = float(s.minimum if s.minimum is not None else -math.inf), float(
        s.maximum if s.maximum is not None else math.inf)
    if d.clip is not None and (d.clip[0] < lo or d.clip[1] > hi):
        raise fail(where, f"clip {list(d.clip)} leaves the range of '{s.name}': {s.allowed()}")
    support = d.support()
    assert support is not None
    if support[0] < lo or support[1] > hi:
        rule = (" (mean +- 6 sd); add clip: [lo, hi] inside the range"
                if d.kind in ("normal", "lognormal") else "")
        raise fail(where, f"{d.kind} {list(d.args)} can produce values in [{support[0]:g}, "
                   f"{support[1]:g}], outside {s.allowed()}{rule}")


def _fault(raw: Any, i: int, fail: Any) -> FaultTemplate:
    where = f"faults[{i}]"
    if not isinstance(raw, dict):
        raise fail(where, "a fault template is a mapping with fault, probability, tooth, "
                   "onset_s, initial, rate_per_s")
    unknown = set(raw) - _FAULT_KEYS
    if unknown:
        raise fail(f"{where}.{sorted(unknown)[0]}", "unknown field; allowed: "
                   + ", ".join(sorted(_FAULT_KEYS)))
    name = raw.get("fault")
    names = [*FAULT_TEMPLATES, *BEARING_TEMPLATES, *SHAFT_TEMPLATES]
    if name not in names:
        raise fail(f"{where}.fault", f"{name!r}: expected one of " + ", ".join(names))
    p = raw.get("probability", 1.0)
    if not _number(p) or not 0 <= p <= 1:
        raise fail(f"{where}.probability", f"{p!r} is not a number in [0, 1]")
    sev = spec(severity_of(str(name)))
    bearing = name in BEARING_TEMPLATES or name in SHAFT_TEMPLATES   # no tooth
    if bearing and "tooth" in raw:
        raise fail(f"{where}.tooth", f"{name} is a "
                   f"{'bearing' if name in BEARING_TEMPLATES else 'shaft'}'s fault: it has "
                   "no tooth")
    for key in ("onset_s", "initial", "rate_per_s") if bearing else (
            "tooth", "onset_s", "initial", "rate_per_s"):
        if key not in raw:
            raise fail(f"{where}.{key}", "missing")
    tooth = (_distribution({"value": 0}, None, fail, f"{where}.tooth") if bearing
             else _distribution(raw["tooth"], spec(f"{name}_tooth"), fail, f"{where}.tooth"))
    onset = _distribution(raw["onset_s"], None, fail, f"{where}.onset_s")
    initial = _distribution(raw["initial"], sev, fail, f"{where}.initial")
    rate = _distribution(raw["rate_per_s"], None, fail, f"{where}.rate_per_s")
    for d, key in ((onset, "onset_s"), (rate, "rate_per_s")):
        support = d.support()
        if d.kind == "choice" or d.kind == "value":
            support = (min(d.args), max(d.args)) if all(_number(a) for a in d.args) else None
        if support is None or support[0] < 0:
            raise fail(f"{where}.{key}", "expected numbers >= 0 (add clip: [0, ...])")
    top = float(raw.get("max", sev.maximum if sev.maximum is not None else 1.0))
    if sev.maximum is not None and not 0 < top <= sev.maximum:
        raise fail(f"{where}.max", f"{top!r}: expected a severity in (0, {sev.maximum:g}]")
    return FaultTemplate(str(name), float(p), tooth, onset, initial, rate, top)


def _operating(raw: Any, i: int, fail: Any) -> dict[str, Any]:
    where = f"operating[{i}]"
    if not isinstance(raw, dict) or ("set" in raw) == ("ramp" in raw):
        raise fail(where, "an operating event has at_s and either set or ramp (with over_s)")
    unknown = set(raw) - {"at_s", "over_s", "set", "ramp", "label"}
    if unknown:
        raise fail(f"{where}.{sorted(unknown)[0]}", "unknown field")
    at = raw.get("at_s")
    at_d: Any = _distribution(at, None, fail, f"{where}.at_s") if isinstance(at, dict) else at
    if not isinstance(at_d, Distribution) and (not _number(at_d) or at_d < 0):
        raise fail(f"{where}.at_s", f"{at!r} is not seconds >= 0 or a distribution")
    over = raw.get("over_s", 0.0)
    if not _number(over) or over < 0:
        raise fail(f"{where}.over_s", f"{over!r} is not seconds >= 0")
    ramp = "ramp" in raw
    values = raw["ramp" if ramp else "set"]
    if not isinstance(values, dict) or not values:
        raise fail(where, "expected a mapping of parameters to distributions")
    dists = {str(n): _distribution(d, spec_or_fail(str(n), fail), fail, f"{where}.{n}")
             for n, d in values.items()}
    return {"at_s": at_d, "over_s": float(over), "ramp": ramp, "values": dists,
            "label": str(raw.get("label", f"operating {i}"))}


def as_plain(values: Mapping[str, Any]) -> dict[str, Any]:
    """Numpy scalars to Python ones (for YAML, JSON and Parquet)."""
    return {k: (v.item() if hasattr(v, "item") else v) for k, v in values.items()}
