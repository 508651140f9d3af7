"""The one parameter schema: names, units, defaults, ranges and descriptions.

Everything that names a parameter reads it from here: the integrator, the
command line (``--set``), the ROS parameter descriptors, config/gear_sim.yaml
and the parameter table of the README (``gear_sim params --markdown``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

from gear_sim_ros.errors import ParameterError

Kind = Literal["float", "int", "str", "bool"]
Scope = Literal["model", "numerics", "pacing", "node", "diagnostics"]

ParamValue = float | int | str | bool


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: what it is, its unit, default and what values it allows."""

    name: str
    kind: Kind
    default: ParamValue
    description: str
    unit: str = ""
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[str, ...] = ()
    scope: Scope = "model"
    read_only: bool = False

    def allowed(self) -> str:
        """Human-readable statement of the allowed values."""
        if self.kind in ("float", "int"):
            unit = f" {self.unit}" if self.unit else ""
            kind = "a number" if self.kind == "float" else "an integer"
            fmt = _fmt if self.kind == "float" else _fmt_int
            return f"{kind} in [{fmt(self.minimum)}, {fmt(self.maximum)}]{unit}"
        if self.kind == "str":
            return "one of " + ", ".join(repr(c) for c in self.choices)
        return "true or false"

    def validate(self, value: Any) -> ParamValue:
        """Return ``value`` converted to this parameter's kind, or raise ParameterError."""
        where = f"parameter '{self.name}' = {value!r}"
        if self.kind == "bool":
            if isinstance(value, bool):
                return value
            if isinstance(value, str) and value.lower() in ("true", "false"):
                return value.lower() == "true"
            raise ParameterError(f"{where}: wrong type, expected {self.allowed()}")
        if self.kind == "str":
            if not isinstance(value, str) or value not in self.choices:
                raise ParameterError(f"{where}: expected {self.allowed()}")
            return value
        number = _to_number(value, self.kind, where, self.allowed())
        if not math.isfinite(number):
            raise ParameterError(f"{where}: not a finite number, expected {self.allowed()}")
        assert self.minimum is not None and self.maximum is not None
        if not self.minimum <= number <= self.maximum:
            raise ParameterError(f"{where}: out of range, expected {self.allowed()}")
        return number


def _fmt(x: float | None) -> str:
    return "-inf" if x is None else f"{x:g}"


def _fmt_int(x: float | None) -> str:
    return "-inf" if x is None else str(int(x))


def _to_number(value: Any, kind: Kind, where: str, allowed: str) -> float | int:
    if isinstance(value, bool):
        raise ParameterError(f"{where}: wrong type, expected {allowed}")
    if isinstance(value, str):
        try:
            value = float(value) if kind == "float" else int(value)
        except ValueError:
            raise ParameterError(f"{where}: not a number, expected {allowed}") from None
    if kind == "int":
        if isinstance(value, float) and value.is_integer():
            return int(value)
        if not isinstance(value, int):
            raise ParameterError(f"{where}: wrong type, expected {allowed}")
        return value
    if not isinstance(value, int | float):
        raise ParameterError(f"{where}: wrong type, expected {allowed}")
    return float(value)


def _f(name: str, default: float, lo: float, hi: float, unit: str, text: str,
       scope: Scope = "model", read_only: bool = False) -> ParamSpec:
    return ParamSpec(name, "float", default, text, unit, lo, hi, scope=scope,
                     read_only=read_only)


SCHEMA: tuple[ParamSpec, ...] = (
    # The model of Eq. 11; defaults are the paper's set 4.1 with Ra = 0.8 um, D = 1.1.
    _f("ra1", 0.8, 0.0, 50.0, "um", "arithmetic mean roughness Ra of gear 1's tooth surface"),
    _f("ra2", 0.8, 0.0, 50.0, "um", "arithmetic mean roughness Ra of gear 2's tooth surface"),
    _f("d1", 1.1, 1.01, 1.99, "", "fractal dimension D of gear 1's tooth surface (1 < D < 2)"),
    _f("d2", 1.1, 1.01, 1.99, "", "fractal dimension D of gear 2's tooth surface (1 < D < 2)"),
    _f("b0", 0.0, 0.0, 5.0, "b_c", "initial half-backlash b0, in units of"
       " the characteristic length b_c"),
    _f("epsilon", 0.1, 0.0, 0.9, "", "mesh stiffness variation k_har/k_hm"),
    _f("zeta", 0.1, 0.0, 2.0, "", "damping ratio c_h/(2 m_e w_n)"),
    _f("fm", 0.2, 0.0, 5.0, "", "mean dimensionless load f_m/(m_e b_c w_n^2)"),
    _f("fah", 0.05, 0.0, 2.0, "", "dimensionless static transmission error amplitude e_r/b_c"),
    _f("omega_h", 0.85, 0.05, 5.0, "", "mesh frequency over natural frequency w_h/w_n"),
    # How the W-M roughness and the dead zone are realised (MODEL.md section 4).
    _f("lambda_wm", 1.5, 1.05, 3.0, "", "W-M characteristic scale coefficient lambda",
       scope="numerics"),
    ParamSpec("wm_terms", "int", 12, "number of W-M terms, k = wm_first_k .. wm_first_k+wm_terms-1",
              "", 1, 30, scope="numerics"),
    ParamSpec("wm_first_k", "int", 1, "first index k of the W-M sum: 1 is the reading the "
              "paper's published values support (docs/reproduction.md), 0 is Eq. 5 as printed",
              "", 0, 10, scope="numerics"),
    ParamSpec("wm_scaling", "str", "ra_over_rad",
              "height of each W-M series: ra_over_rad (Eq. 7, xi = Ra/RaD(D): Ra fixes the "
              "mean deviation) or ra (xi = Ra, not divided by RaD(D): the height grows with D)",
              choices=("ra_over_rad", "ra"), scope="numerics"),
    _f("bc_um", 1000.0, 0.1, 1.0e6, "um",
       "characteristic length b_c in micrometres: Ra enters Eq. 9 as Ra/bc_um", scope="numerics"),
    ParamSpec("backlash_model", "str", "double_flank",
              "how f'_h treats b'_h < 0: double_flank (each flank a unilateral spring), "
              "clamp (b'_h floored at 0) or branch_order (the if/else order of Eq. 4)",
              choices=("double_flank", "clamp", "branch_order"), scope="numerics"),
    _f("max_step_tau", 0.02, 1e-4, 0.2, "tau", "largest internal RK4 step in nominal time",
       scope="numerics"),
    # Physical time scale and output sampling.
    _f("natural_frequency_hz", 1000.0, 1.0, 1.0e5, "Hz",
       "natural frequency f_n = w_n/(2 pi); tau = 2 pi f_n t", scope="pacing", read_only=True),
    _f("sample_rate_hz", 20000.0, 10.0, 1.0e6, "Hz", "output sample rate",
       scope="pacing", read_only=True),
    # Node-only settings.
    _f("publish_rate_hz", 50.0, 1.0, 1000.0, "Hz", "blocks published per second",
       scope="node", read_only=True),
    _f("real_time_factor", 1.0, 0.0, 1000.0, "",
       "simulated seconds per wall-clock second; 0 runs as fast as possible", scope="node"),
    ParamSpec("publish_clock", "bool", True, "publish the simulation time on /clock once per block",
              scope="node", read_only=True),
    # diagnostics_node.
    ParamSpec("window_samples", "int", 16384, "samples in the rolling analysis window (FFT length)",
              "samples", 256, 1 << 20, scope="diagnostics"),
    _f("update_rate_hz", 10.0, 0.1, 100.0, "Hz", "spectrum, Poincare map and status updates",
       scope="diagnostics", read_only=True),
    ParamSpec("poincare_points", "int", 256, "latest Poincare points published on gear/poincare",
              "points", 8, 100000, scope="diagnostics"),
    _f("mesh_phase", 0.0, 0.0, 6.283185307179586, "rad",
       "mesh phase W tau (mod 2 pi) at which the Poincare section is taken", scope="diagnostics"),
)

NODE_SCOPES: dict[str, tuple[Scope, ...]] = {
    "gear_node": ("model", "numerics", "pacing", "node"),
    "diagnostics_node": ("diagnostics",),
}

SPECS: dict[str, ParamSpec] = {spec.name: spec for spec in SCHEMA}


def spec(name: str) -> ParamSpec:
    """The spec of ``name``; ParameterError naming the known parameters if there is none."""
    try:
        return SPECS[name]
    except KeyError:
        known = ", ".join(SPECS)
        raise ParameterError(f"unknown parameter '{name}'; known parameters: {known}") from None


def defaults(scopes: Iterable[Scope] | None = None) -> dict[str, ParamValue]:
    """The default value of every parameter (of the given scopes, if named)."""
    wanted: set[str] | None = set(scopes) if scopes is not None else None
    return {s.name: s.default for s in SCHEMA if wanted is None or s.scope in wanted}


def resolve(overrides: Mapping[str, Any] | None = None,
            base: Mapping[str, ParamValue] | None = None) -> dict[str, ParamValue]:
    """Defaults (or ``base``) updated with validated ``overrides``; raises ParameterError."""
    values = dict(base) if base is not None else defaults()
    for name, value in (overrides or {}).items():
        values[name] = spec(name).validate(value)
    return values


def parse_assignment(text: str) -> tuple[str, ParamValue]:
    """Parse ``NAME=VALUE`` from the command line into a validated pair."""
    name, sep, raw = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise ParameterError(f"expected NAME=VALUE, got {text!r}")
    return name, spec(name).validate(raw.strip())
