"""python -m gear_sim_ros.apps.cli: the gear_sim command."""

import sys

from gear_sim_ros.apps.cli import main

sys.exit(main())
