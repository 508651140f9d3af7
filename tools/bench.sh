#!/usr/bin/env bash
# Run one benchmark (or all): bash tools/bench.sh [integrator|node|...]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash tools/setup.sh
# shellcheck disable=SC1091
. tools/env.sh
if [ $# -eq 0 ]; then set -- bench/bench_*.py; else set -- "${@/#/bench/bench_}"; set -- "${@/%/.py}"; fi
for b in "$@"; do echo "== $b"; python "$b"; done
