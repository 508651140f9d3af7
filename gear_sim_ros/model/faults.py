"""Localized tooth faults: which tooth is in mesh, and what a fault does to it.

Tooth j of gear g is in mesh during mesh cycle c when c mod z_g == j (tooth 0 of
each gear meshes in the first cycle after the start), so a fault on it recurs once
per revolution of its gear, at the exact mesh phase of that tooth. Within the
tooth's cycle, phi in [0, 2 pi) is the mesh phase; the windows below are smooth
(continuous with their first two derivatives), so RK4 needs no extra kink handling:

- crack (``crack{g}_severity`` s): the mesh stiffness is multiplied by
  1 - s (1 - cos phi)/2, the loss s at mid-cycle, none at the cycle's ends;
- chip or missing tooth (``chip{g}_fraction`` f): the tooth carries no load over the
  middle fraction f of its cycle: the stiffness is multiplied by 1 - w_f(phi), with
  w_f = cos^4((phi - pi)/(2 f)) for |phi - pi| < pi f (1 at mid-cycle), 0 elsewhere;
  f = 1 is a missing tooth;
- spall / pitting (``spall{g}_depth_um`` d, ``spall{g}_width`` f): a profile
  deviation e_s = (d/b_c) w_f(phi) over the middle fraction f of the cycle. It enters
  as transmission error does (Eq. 1): forcing -e_s'' = -(d/b_c)(w_f'' Omega^2 +
  w_f' Omega'), and the published DTE includes it.

Faults on the teeth of both gears that meet in a cycle combine: crack losses add,
chip factors multiply, spall deviations add.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.errors import ParameterError

KINDS = ("crack", "chip", "spall")
# Per tooth: crack severity, chip fraction, spall depth in b_c, spall width fraction.
CRACK, CHIP, SPALL_DEPTH, SPALL_WIDTH = range(4)
SEVERITY = {"crack": "severity", "chip": "fraction", "spall": "depth_um"}


def fault_names(gear: int) -> list[str]:
    """The schema names of gear ``gear``'s fault parameters."""
    return [f"crack{gear}_tooth", f"crack{gear}_severity", f"chip{gear}_tooth",
            f"chip{gear}_fraction", f"spall{gear}_tooth", f"spall{gear}_depth_um",
            f"spall{gear}_width"]


def check_teeth(v: Mapping[str, Any]) -> None:
    """Every fault sits on a tooth the gear has."""
    for g in (1, 2):
        z = int(v[f"teeth{g}"])
        for kind in KINDS:
            tooth = int(v[f"{kind}{g}_tooth"])
            if tooth >= z:
                raise ParameterError(
                    f"'{kind}{g}_tooth' = {tooth} is beyond gear {g}'s {z} teeth "
                    f"(teeth{g} = {z}: allowed 0 .. {z - 1})")


def tooth_tables(v: Mapping[str, Any]) -> tuple[NDArray[np.float64], NDArray[np.float64], bool]:
    """(gear 1's table, gear 2's table, any fault) for the kernel: one row per tooth,
    columns crack severity, chip fraction, spall depth (b_c), spall width."""
    tables = []
    bc_um = float(v["bc_um"])
    for g in (1, 2):
        t = np.zeros((int(v[f"teeth{g}"]), 4))
        t[int(v[f"crack{g}_tooth"]), CRACK] = float(v[f"crack{g}_severity"])
        t[int(v[f"chip{g}_tooth"]), CHIP] = float(v[f"chip{g}_fraction"])
        spall = int(v[f"spall{g}_tooth"])
        t[spall, SPALL_DEPTH] = float(v[f"spall{g}_depth_um"]) / bc_um
        t[:, SPALL_WIDTH] = float(v[f"spall{g}_width"])
        tables.append(t)
    faulty = bool(np.any(tables[0][:, :3]) or np.any(tables[1][:, :3]))
    return tables[0], tables[1], faulty


def active(v: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The faults in force: type, gear, tooth and severity (in the parameter's unit)."""
    out = []
    for g in (1, 2):
        for kind in KINDS:
            sev = float(v[f"{kind}{g}_{SEVERITY[kind]}"])
            if sev > 0.0:
                out.append({"type": kind, "gear": g, "tooth": int(v[f"{kind}{g}_tooth"]),
                            "severity": sev, "unit": "" if kind != "spall" else "um"})
    return out
