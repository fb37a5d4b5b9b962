#!/usr/bin/env bash
# Fleet throughput on this machine: one Ray worker node (a head that only schedules + one
# worker with CPUS CPUs) runs N synthetic drives of F frames, --threads 1 per drive, and reports
# drives/hour per node and the fleet's own overhead per task (docs/fleet.md 3).
#   bash tools/fleet/bench_fleet.sh BUILD/tools/ffvo [N=8] [F=48] [CPUS=2] [MODEL=tiny int8]
set -euo pipefail
ffvo=$(readlink -f "$1")
n=${2:-8}
frames=${3:-48}
cpus=${4:-2}
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$(dirname "$ffvo")/.." && pwd)
source "$src/tools/fleet/local_cluster.sh"
fleet_venv "${FFVO_FLEET_VENV:-$build/fleet-venv}" || exit 1
tmp=$(mktemp -d /tmp/ffvo-bench.XXXXXX)
cluster_init "$tmp"
trap 'cluster_teardown; rm -rf "$tmp"' EXIT

model=${5:-$tmp/tiny.ffvo}
[ -f "$model" ] || "$ffvo" convert "$src/tests/data/golden/tiny_ffvo.safetensors" --out "$model" --precision int8 > /dev/null
mkdir -p "$tmp/drives"
: > "$tmp/drives.jsonl"
for i in $(seq 0 $((n - 1))); do
  "$ffvo" synth --out "$tmp/drives/d$i" --seed $((100 + i)) --split test --frames "$frames" --width 224 \
    --height 70 --supersample 1 > /dev/null
  echo "{\"id\": \"d$i\", \"path\": \"drives/d$i\", \"gt\": \"drives/d$i/poses.txt\", \"options\": {\"chunk\": 12, \"overlap\": 6, \"width\": 224, \"conf\": 0, \"no-edge-filter\": true}}" >> "$tmp/drives.jsonl"
done
cluster_start_head 0
cluster_start_worker w1 "$cpus" 4000000000
echo "bench_fleet: load before: $(cut -d' ' -f1-3 /proc/loadavg)"
"$FLEET_PY" "$src/tools/fleet/ffvo_fleet.py" run "$tmp/drives.jsonl" --out "$tmp/root" --model "$model" \
  --address "$CLUSTER_ADDRESS" --ffvo "$ffvo" --threads 1
echo "bench_fleet: load after: $(cut -d' ' -f1-3 /proc/loadavg)"
"$FLEET_PY" - "$tmp/root/summary.json" "$cpus" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
cpus = int(sys.argv[2])
runs = [r for r in s["per_drive"] if r["status"] == "done"]
ffvo_s = sum(r["wall_s"] for r in runs)
print(f"bench_fleet: {len(runs)} drives x {runs[0]['frames']} frames in {s['wall_s']:.1f} s wall = "
      f"{s['drives_per_hour']:.0f} drives/hour on one {cpus}-CPU node; ffvo itself {ffvo_s:.1f} s "
      f"(sum); fleet overhead per task {(s['wall_s'] * cpus - ffvo_s) / len(runs):.2f} s "
      f"(wall x slots - ffvo, over drives)")
PY
