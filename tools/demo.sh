#!/usr/bin/env bash
# The main job, set-up included: gear_node, diagnostics_node and recorder_node stream and
# record for a few seconds (with a live parameter change), then the recording is summarised
# and its report figure written. Output goes to ./demo_output (or $GEAR_SIM_DEMO_DIR).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash tools/setup.sh
# shellcheck disable=SC1091
. tools/env.sh
exec python -m gear_sim_ros.apps.demo --out "${GEAR_SIM_DEMO_DIR:-$ROOT/demo_output}" "$@"
