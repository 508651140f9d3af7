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
rec="" node=""
# Whatever fails, stop both nodes and leave nothing behind.
trap '[ -n "$node" ] && kill -INT "$node" 2>/dev/null; [ -n "$rec" ] && kill -INT "$rec" 2>/dev/null; wait; rm -rf "$out"' EXIT
recorder_node -o "$out/wear" /wear/gear/p /wear/gear/velocity /wear/gear/mesh_force \
    /wear/gear/backlash /wear/gear/parameters /wear/gear/condition 2> "$out/rec.log" &
rec=$!
sleep 3
gear_node --ros-args -r __ns:=/wear -p scenario_file:="$ROOT/docs/scenarios/wear_ra.yaml" \
    2> "$out/node.log" &
node=$!
# The clock is the recording's: 34 s of simulated time (1700 blocks of gear/p at 50 Hz),
# however long the start takes; a failure if that does not happen within 10 minutes.
python - "$out/wear" <<'PY'
import sys, time, yaml
from pathlib import Path
meta, deadline = Path(sys.argv[1]) / "metadata.yaml", time.monotonic() + 600
def blocks():
    try:
        info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
        return next((t["message_count"] for t in info["topics_with_message_count"]
                     if t["topic_metadata"]["name"] == "/wear/gear/p"), 0)
    except (OSError, TypeError, KeyError, yaml.YAMLError):
        return 0
while blocks() < 1700:
    if time.monotonic() > deadline:
        sys.exit("wear_live: the recording did not reach 34 s of gear/p within 10 minutes")
    time.sleep(0.5)
PY
kill -INT "$node"; wait "$node"; node=""
sleep 1
kill -INT "$rec"; wait "$rec"; rec=""
gear_sim info "$out/wear" | tail -4
gear_sim report "$out/wear" --namespace wear --at 4 16 29 -o docs/figures/wear_live.png
