"""A measurement's synthesized tacho set right by the speed its mesh line gives.

``gear_sim import`` without ``--tacho`` makes gear/tacho from the speed given; the tools
that average synchronously (``gear_sim indicators``, ``gears``, ``report --trend``,
``diagnose``) read it as a tachometer. Where the gears are known, the record's own mesh
line places the speed (analysis.mesh_speed), and the tacho's times are scaled to it: for a
steady speed the pulses of a speed k times the one given fall at 1/k times the times.
"""

from __future__ import annotations

from collections.abc import Mapping

from numpy.typing import NDArray

from gear_sim_ros.analysis.mesh_speed import mesh_speed, placed_note, tacho_scale, unplaced_note
from gear_sim_ros.io.reader import Recording, mesh_places_speed, tacho_synthesized
from gear_sim_ros.model import stages

Series = Mapping[str, tuple[NDArray, NDArray]]


def tacho_time_scale(rec: Recording, prefix: str, namespace: str = "",
                     got: Series | None = None) -> tuple[float, str | None]:
    """(what the recorded gear/tacho's times are multiplied by, a note saying so): 1 and
    None unless ``rec`` is a measurement whose mesh line places the speed
    (io.reader.mesh_places_speed). ``got``: its acceleration and shaft-1 speed where the
    caller has read them already (Recording.series_of), else they are read."""
    conditions = rec.conditions(namespace)
    if not tacho_synthesized(conditions):      # a simulation, or a measured tacho: as is
        return 1.0, None
    params = rec.parameters(prefix)
    if not mesh_places_speed(conditions, params):
        return 1.0, None
    wanted = [prefix + "gear/acceleration", prefix + "gear/shaft1_speed"]
    if got is None or any(w not in got for w in wanted):
        got = rec.series_of(wanted)
    _, a = got[wanted[0]]
    given = float(got[wanted[1]][1].mean()) / 60.0
    teeth = stages.teeth(params)[0][0]
    found = mesh_speed(a, float(params["accel_rate_hz"]), given, teeth)
    if found is None:
        return 1.0, unplaced_note(given, teeth)
    scale = tacho_scale(found, given)
    return scale, (placed_note(found, given) if scale != 1.0 else None)
