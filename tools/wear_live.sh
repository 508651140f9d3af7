#!/usr/bin/env bash
# The paper's trend in one live run: gear_node runs docs/scenarios/wear_ra.yaml (Ra 0.8 -> 12.5
# um on both gears over 24 s), recorder_node records it, and gear_sim report draws three
# windows of it with the recorded wear: docs/figures/wear_live.png.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash tools/setup.sh
# shellcheck disable=SC1091
. tools/env.sh
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$((1 + $$ % 100))}"
out="$(mktemp -d)"
recorder_node -o "$out/wear" /wear/gear/p /wear/gear/velocity /wear/gear/mesh_force \
    /wear/gear/backlash /wear/gear/parameters /wear/gear/condition 2> "$out/rec.log" &
rec=$!
sleep 3
gear_node --ros-args -r __ns:=/wear -p scenario_file:="$ROOT/docs/scenarios/wear_ra.yaml" \
    2> "$out/node.log" &
node=$!
sleep 34
kill -INT "$node"; wait "$node"
sleep 1
kill -INT "$rec"; wait "$rec"
gear_sim info "$out/wear" | tail -4
gear_sim report "$out/wear" --namespace wear --at 4 16 29 -o docs/figures/wear_live.png
rm -rf "$out"
