#!/usr/bin/env bash
# Back-end robustness on chunk noise the back end does not assume (issue 16 §1): `ffvo simulate`
# on KITTI ground truths with a drive-long random walk in log-scale, correlated rotation drift,
# one chunk whose point maps are 2x too far (its poses not), and an overlap with half its frames
# missing; a table of ATE without / with loops, the chunk alignments' inlier shares and the
# chunks reported bad. A unit-level check of the back end (docs/long_horizon.md).
#
# usage: tools/eval_backend_noise.sh [OUT_DIR]   (default out/eval_noise)
#   env: FFVO (default build/tools/ffvo), GT_DIR (KITTI gt_poses, default ../shared/...),
#        SEQS ("00 05 07")
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-out/eval_noise}
ffvo=${FFVO:-$root/build/tools/ffvo}
gt_dir=${GT_DIR:-$root/../shared/data/kitti_odom_eval/dataset/kitti_odom/gt_poses}
seqs=${SEQS:-00 05 07}
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3
[ -d "$gt_dir" ] || { echo "eval_backend_noise: error: $gt_dir: no KITTI ground truth (set GT_DIR)" >&2; exit 1; }
mkdir -p "$out"
declare -A noise=(
  [none]=""
  [log-scale-walk]="--log-scale-walk 0.002"
  [rotation-drift]="--rot-drift 0.005"
  [chunk-2x-scale]="--bad-scale-chunk MID"
  [overlap-half-missing]="--drop-overlap-chunk MID"
)
order="none log-scale-walk rotation-drift chunk-2x-scale overlap-half-missing"
rows=()
for s in $seqs; do
  n=$(wc -l < "$gt_dir/$s.txt")
  mid=$(( (n - 60) / 60 / 2 ))  # the middle chunk (120/60 schedule)
  for k in $order; do
    args=${noise[$k]//MID/$mid}
    # shellcheck disable=SC2086
    "$ffvo" simulate --gt "$gt_dir/$s.txt" --out "$out/sim_${s}_$k" --run --json "$out/${s}_$k.json" $args \
      > "$out/${s}_$k.log" 2> "$out/${s}_$k.err"
    rows+=("$s:$k:$args:$out/${s}_$k.json")
  done
done
"$py" - "$out/noise_table.md" "${rows[@]}" <<'PY'
import json, sys
lines = ["| seq | noise | flags | ATE without loops, m (% of path) | ATE with loops, m | loops accepted | "
         "inliers mean / min | bad chunks reported |", "|---|---|---|---|---|---|---|---|"]
for spec in sys.argv[2:]:
    s, k, flags, path = spec.split(":")
    j = json.load(open(path))
    lines.append("| %s | %s | `%s` | %.2f (%.2f %%) | %.2f | %d / %d | %.2f / %.2f | %s |" % (
        s, k, flags or "-", j["ate_no_loops_m"], j["ate_no_loops_percent"], j["ate_loops_m"],
        j["loops_accepted"], j["loop_candidates"], j["inlier_fraction_mean"], j["inlier_fraction_min"],
        ", ".join(str(b) for b in j["bad_chunks"]) or "none"))
open(sys.argv[1], "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
