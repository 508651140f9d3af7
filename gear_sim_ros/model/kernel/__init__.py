"""The compiled hot loop: fixed-step RK4 on Eq. 11 with located dead-zone kinks.

Each output sample is split into ``n_sub`` equal RK4 steps. Within a step the
contact state is frozen, so RK4 sees a smooth right-hand side; when the state
at the end of a step differs from the start, the crossing is found on the
step's cubic Hermite interpolant (Illinois method) and the step is split there.

Speed and load may ramp: within one call Omega_h(tau) and F_m(tau) are linear
in tau, so the mesh phase theta_h is a quadratic, exact at every RK4 stage, and
the static transmission error's second derivative carries the angular
acceleration: -e'' = F_ah (Omega^2 cos theta + Omega' sin theta).

The W-M terms run along tau (the paper's time reading) or along each gear's
rotation angle (the position reading, where a term is an integer shaft order).
Their sines and the mesh phase's are advanced by rotation recurrences, two per
step: a constant rotation at constant speed, a chirp (the rotation itself
rotated) while the speed ramps. Every output sample re-seeds them exactly from
its tau or its mesh phase, so a run cut into blocks equals one long run bit for bit.

State: [p, p', mesh phase in [0, 2 pi), completed mesh cycles].

The package, by purpose: contact.py (the dead zone), forcing.py (W-M sum, mesh phase,
load), tooth_faults.py (localized faults), step.py (RK4, kink location, the sample loop).
"""

from __future__ import annotations

from gear_sim_ros.model.kernel.constants import MAX_EVENTS_PER_STEP, ROOT_TOL, TWO_PI
from gear_sim_ros.model.kernel.contact import contact_of, flank_signs
from gear_sim_ros.model.kernel.step import advance

__all__ = ["MAX_EVENTS_PER_STEP", "ROOT_TOL", "TWO_PI", "advance", "contact_of", "flank_signs"]
