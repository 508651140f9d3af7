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
exec python -m pytest -n 2 --dist loadfile test "$@"
