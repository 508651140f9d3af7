#!/usr/bin/env bash
# Regenerate docs/reproduction.md (and, later, its figures).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash tools/setup.sh
# shellcheck disable=SC1091
. tools/env.sh
python tools/reproduce.py docs/reproduction.md
echo "wrote docs/reproduction.md" >&2
