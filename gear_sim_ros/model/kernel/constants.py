"""The kernel's fixed numbers."""

from __future__ import annotations

import math

MAX_EVENTS_PER_STEP = 16   # kinks located in one RK4 step at most
ROOT_TOL = 1e-13           # a kink's tau, to this tolerance
TWO_PI = 2.0 * math.pi
