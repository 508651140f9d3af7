#!/usr/bin/env bash
# The faults issue's scenario through the condition indicators: gear_sim simulates
# docs/scenarios/crack_growth.yaml (30 s healthy, then a crack on gear 1 growing from 2 % to
# 50 % over 60 s) at the default physical gearbox with the accelerometer's noise on, then
# `gear_sim indicators` writes the windows (and says which indicator warned first, at what
# severity) and `gear_sim report --trend` draws docs/figures/indicator_trend.png.
# About 2 minutes; the recording (about 0.5 GB) goes to a temporary directory.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash tools/setup.sh
# shellcheck disable=SC1091
. tools/env.sh
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
gear_sim simulate --scenario docs/scenarios/crack_growth.yaml --duration-s 90 \
    -o "$out/crack.mcap" > /dev/null
gear_sim indicators "$out/crack.mcap" -o "$out/indicators.csv"
gear_sim report --trend "$out/crack.mcap" -o docs/figures/indicator_trend.png
