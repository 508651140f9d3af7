"""Parameter files: plain YAML or ROS 2 ``--params-file`` form, and the generated config."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from gear_sim_ros.errors import ParameterError
from gear_sim_ros.model.schema import NODE_SCOPES, SCHEMA, SPECS, ParamValue, resolve

NODE_NAME = "gear_node"


def _applies(key: str, node: str) -> bool:
    """Whether a params-file section (``gear_node``, ``/ns/gear_node``, ``/**``) is node's."""
    key = key.strip("/")
    return key in ("**", node) or key.endswith("/" + node)


def load_params(path: str | Path, node: str = NODE_NAME) -> dict[str, ParamValue]:
    """Validated overrides from ``path``.

    Accepts ``{name: value}`` or the ROS form ``{<node>|/**/<node>|/**: {ros__parameters: ...}}``
    (only the sections that apply to ``node``). Raises ParameterError naming the file.
    """
    path = Path(path)
    try:
        data: Any = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read parameter file: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ParameterError(f"{path}: not valid YAML: {exc}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ParameterError(f"{path}: expected a mapping of parameter names to values")
    flat: dict[str, Any] = {}
    for key, value in data.items():
        if isinstance(value, dict) and "ros__parameters" in value:
            if _applies(str(key), node):
                flat.update(value["ros__parameters"] or {})
        else:
            flat[key] = value
    try:
        resolved = resolve(flat)
    except ParameterError as exc:
        raise ParameterError(f"{path}: {exc}") from None
    return {name: resolved[name] for name in flat}


def config_yaml() -> str:
    """config/gear_sim.yaml as generated from the schema (every default, with units)."""
    lines = ["# Generated from gear_sim_ros/model/schema.py by `gear_sim params --yaml`;",
             "# edit the schema, not this file. Use: --ros-args --params-file gear_sim.yaml"]
    for node, scopes in NODE_SCOPES.items():
        lines += [f"/**/{node}:", "  ros__parameters:"]  # any namespace
        for s in SCHEMA:
            if s.scope not in scopes:
                continue
            value = yaml.safe_dump(s.default, default_flow_style=True).strip()
            value = value.removesuffix("...").strip()
            unit = f" [{s.unit}]" if s.unit else ""
            ro = " (read-only)" if s.read_only else ""
            # A derived member stays a comment: giving both members of a pair in one file
            # would make every edit of one a contradiction of the other.
            mark = f"# derived when configure_by = {s.derived_in}: " if s.derived_in == str(
                SPECS["configure_by"].default) else ""
            lines.append(f"    {mark}{s.name}: {value}  # {s.description}{unit}; "
                         f"{s.allowed()}{ro}")
    return "\n".join(lines) + "\n"
