"""A measurement's synthesized tacho set right by the speed its mesh line gives.

``gear_sim import`` without ``--tacho`` makes gear/tacho from the speed given; the tools
that average synchronously (``gear_sim indicators``, ``gears``, ``report --trend``,
``diagnose``) read it as a tachometer. Where the gears are known, the record's own mesh
line places the speed (analysis.mesh_speed), and the tacho's times are scaled to it: for a
steady speed the pulses of a speed k times the one given fall at 1/k times the times.
"""

from __future__ import annotations

from gear_sim_ros.analysis.mesh_speed import mesh_speed, placed_note, tacho_scale
from gear_sim_ros.io.reader import Recording, gears_known
from gear_sim_ros.model import stages


def tacho_time_scale(rec: Recording, prefix: str, namespace: str = ""
                     ) -> tuple[float, str | None]:
    """(what the recorded gear/tacho's times are multiplied by, a note saying so): 1 and
    None unless ``rec`` is a measurement with a synthesized tacho and known gears."""
    conditions = rec.conditions(namespace)
    if not (conditions and conditions[0].get("measured")
            and conditions[0].get("tacho") != "measured" and gears_known(conditions)):
        return 1.0, None
    params = rec.parameters(prefix)
    if int(params.get("tacho_shaft", 1)) != 1 or stages.count(params) < 1:
        return 1.0, None
    got = rec.series_of([prefix + "gear/acceleration", prefix + "gear/shaft1_speed"])
    _, a = got[prefix + "gear/acceleration"]
    given = float(got[prefix + "gear/shaft1_speed"][1].mean()) / 60.0
    teeth = stages.teeth(params)[0][0]
    found = mesh_speed(a, float(params["accel_rate_hz"]), given, teeth)
    if found is None:
        return 1.0, (f"the tacho was made from the speed given ({60 * given:.1f} rpm) and no "
                     f"mesh line ({teeth} x the shaft) stands within 2 % of it to check it: "
                     "the synchronous averages smear if it is off")
    scale = tacho_scale(found, given)
    if scale == 1.0:
        return 1.0, None
    return scale, placed_note(found, given)

