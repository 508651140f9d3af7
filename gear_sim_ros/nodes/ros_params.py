"""ROS parameter descriptors and validation, read from the one schema."""

from __future__ import annotations

from collections.abc import Iterable

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

from gear_sim_ros.errors import ParameterError
from gear_sim_ros.model.schema import SPECS, ParamSpec, ParamValue, Scope, resolve, spec

_TYPES = {"float": ParameterType.PARAMETER_DOUBLE, "int": ParameterType.PARAMETER_INTEGER,
          "str": ParameterType.PARAMETER_STRING, "bool": ParameterType.PARAMETER_BOOL}


def descriptor(s: ParamSpec) -> ParameterDescriptor:
    """What `ros2 param describe` shows: type, description with unit and range, read-only."""
    unit = f" [{s.unit}]" if s.unit else ""
    d = ParameterDescriptor(name=s.name, type=_TYPES[s.kind], read_only=s.read_only,
                            description=f"{s.description}{unit}; {s.allowed()}")
    if s.kind == "float":
        assert s.minimum is not None and s.maximum is not None
        d.floating_point_range = [FloatingPointRange(from_value=float(s.minimum),
                                                     to_value=float(s.maximum), step=0.0)]
    elif s.kind == "int":
        assert s.minimum is not None and s.maximum is not None
        d.integer_range = [IntegerRange(from_value=int(s.minimum), to_value=int(s.maximum),
                                        step=1)]
    elif s.kind == "str":
        d.additional_constraints = ("one of: " + ", ".join(s.choices)) if s.choices else (
            s.allowed())
    return d


def declare_schema(node: Node, specs: Iterable[ParamSpec]) -> dict[str, ParamValue]:
    """Declare each spec on ``node``; values given by -p or --params-file win.

    The given values are resolved first, so that the derived member of each of the
    gearbox's coupled pairs (omega_h <-> input_speed_rpm, ...) is declared with the
    value that follows from them. Returns the resolved values; raises
    ParameterError on a bad or inconsistent given value.
    """
    specs = list(specs)
    given_msgs = getattr(node, "_parameter_overrides", {})  # rclpy keeps them by name
    for s in specs:  # -p ra1:=3 means 3.0, as `ros2 param set` takes it (coerce_integers)
        given = given_msgs.get(s.name)
        if s.kind == "float" and given is not None and given.type_ == Parameter.Type.INTEGER:
            given_msgs[s.name] = Parameter(s.name, Parameter.Type.DOUBLE, float(given.value))
    given = {s.name: s.validate(given_msgs[s.name].value) for s in specs if s.name in given_msgs}
    values = resolve(given)
    out: dict[str, ParamValue] = {}
    for s in specs:
        value = node.declare_parameter(s.name, values[s.name], descriptor(s)).value
        out[s.name] = s.validate(value)
    return out


def coerce_integers(params: list[Parameter]) -> list[Parameter]:
    """Pre-set hook: `ros2 param set /gear_node ra1 3` means 3.0 for a double parameter."""
    out = []
    for p in params:
        try:
            s = spec(p.name)
        except ParameterError:
            out.append(p)
            continue
        if s.kind == "float" and p.type_ == Parameter.Type.INTEGER:
            p = Parameter(p.name, Parameter.Type.DOUBLE, float(p.value))
        out.append(p)
    return out


def validate_update(node: Node, params: list[Parameter], scopes: set[Scope]) -> tuple[
        SetParametersResult, dict[str, ParamValue]]:
    """Check an update against the schema; no side effects (a later callback may reject).

    Names the schema does not know are refused, naming the parameter, unless
    rclpy itself declared them on ``node`` (use_sim_time, ...): those pass
    through and are left out of the returned values.
    """
    values: dict[str, ParamValue] = {}
    for p in params:
        try:
            s = SPECS.get(p.name)
            if s is None:
                if node.has_parameter(p.name):
                    continue
                raise ParameterError(
                    f"parameter '{p.name}' is not declared by {node.get_fully_qualified_name()}; "
                    f"its parameters are: {', '.join(_own_names(scopes))}")
            if s.scope not in scopes:
                raise ParameterError(f"parameter '{p.name}' is not a parameter of "
                                     f"{node.get_fully_qualified_name()}")
            values[p.name] = s.validate(p.value)
        except ParameterError as exc:
            return SetParametersResult(successful=False, reason=str(exc)), {}
    return SetParametersResult(successful=True), values


def _own_names(scopes: set[Scope]) -> list[str]:
    return [s.name for s in SPECS.values() if s.scope in scopes]
