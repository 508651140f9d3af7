#!/usr/bin/env bash
# The main job, set-up included: simulate the paper's set 4.1 and print its steady state.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash tools/setup.sh
# shellcheck disable=SC1091
. tools/env.sh
OUT="${GEAR_SIM_DEMO_DIR:-$ROOT/demo_output}"
mkdir -p "$OUT"
gear_sim simulate --duration 3000 --settle 1000 -o "$OUT/set41.npz"
echo "[demo] samples written to $OUT/set41.npz" >&2
