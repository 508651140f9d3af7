#!/usr/bin/env bash
# What a tooth fault looks like in `gear_sim report`: the default physical gearbox at 3000 rpm,
# healthy, with a 20 % root crack on tooth 5 of gear 1, and with that tooth missing; one column
# each, the casing rows showing the tooth's band and the sidebands: docs/figures/fault_report.png.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash tools/setup.sh
# shellcheck disable=SC1091
. tools/env.sh
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
common=(--set configure_by=physical --set input_speed_rpm=3000 --duration-s 1)
gear_sim simulate "${common[@]}" -o "$out/healthy.mcap" > /dev/null
gear_sim simulate "${common[@]}" --set crack1_tooth=5 --set crack1_severity=0.2 \
    -o "$out/crack_20pct.mcap" > /dev/null
gear_sim simulate "${common[@]}" --set chip1_tooth=5 --set chip1_fraction=1 \
    -o "$out/missing_tooth.mcap" > /dev/null
gear_sim report "$out/healthy.mcap" "$out/crack_20pct.mcap" "$out/missing_tooth.mcap" \
    --window 0.5 -o docs/figures/fault_report.png
