#!/usr/bin/env bash
# The whole test suite, set-up included: lint, types, then pytest (unit + integration).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash tools/setup.sh
# shellcheck disable=SC1091
. tools/env.sh
echo "== ruff" && ruff check gear_sim_ros test bench tools launch
echo "== mypy" && mypy
echo "== pytest"
# Two workers (each on its own DDS domain), then the tests whose deadlines are the point
# (marked serial) alone.
python -m pytest -n 2 --dist loadfile -m "not serial" test "$@"
exec python -m pytest -m serial test "$@"
