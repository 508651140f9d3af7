#!/usr/bin/env bash
# Run one benchmark with its options, or all with defaults:
#   bash tools/bench.sh integrator            bash tools/bench.sh node --duration 60
#   bash tools/bench.sh                       (every bench/bench_*.py)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash tools/setup.sh
# shellcheck disable=SC1091
. tools/env.sh
if [ $# -gt 0 ]; then
    name="$1"; shift
    exec python "bench/bench_${name}.py" "$@"
fi
for b in bench/bench_*.py; do echo "== $b"; python "$b"; done
