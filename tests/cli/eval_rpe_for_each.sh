#!/bin/bash
# ffvo eval reproduces evo's saved rpe-for-each results (evo 2018, topics of evo's ROS_example.bag,
# extracted to tests/data/postopt/evo_bag/ by tools/reference/rosbag_poses_to_tum.py): timestamp
# association, no alignment, for each path length 10..50 m the mean translation RPE over all
# reference pairs within 10 % of it.
# usage: eval_rpe_for_each.sh FFVO_BINARY SHARED_DIR
set -euo pipefail
FFVO=$1; SHARED=$2
. "$(dirname "$0")/../common/needs_shared.sh"
needs_shared "$SHARED" data
D=$SHARED/data/evo_test_data/test/data/res_files
B=$(cd "$(dirname "$0")/../data/postopt/evo_bag" && pwd)
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
"$FFVO" eval --help | grep -q -- "--pairs-from-reference" || { echo "--help lacks --pairs-from-reference"; exit 1; }
for run in "ORB-SLAM orb" "S-PTAM sptam"; do
  set -- $run
  unzip -q "$D/${2}_rpe-for-each.zip" -d "$T/$2"
  "$FFVO" eval "$B/groundtruth.tum" "$B/$1.tum" --align none --t-max-diff 0.01 \
    --rpe-unit m --rpe-delta 10,20,30,40,50 --all-pairs --rpe-tol 0.1 --pairs-from-reference \
    --json "$T/$2.json" > "$T/$2.stdout"
  python3 - "$T/$2.json" "$T/$2/stats.json" <<'PY'
import json, sys
out = json.load(open(sys.argv[1])); want = json.load(open(sys.argv[2]))
got = {r["delta"]: r["trans_m"]["mean"] for r in out["rpe"]}
if sorted(got) != sorted(float(k) for k in want):
    sys.exit(f"deltas {sorted(got)} vs evo's bins {sorted(want)}")
for k, v in want.items():
    g = got[float(k)]
    if abs(g - v) > 1e-9 * abs(v):
        sys.exit(f"{sys.argv[1]} {k} m: ffvo mean {g!r} vs evo {v!r}")
    if out["rpe"][0]["pairs_from"] != "reference":
        sys.exit("pairs_from is not reference")
print(f"{sys.argv[1]}: {len(want)} means match evo's rpe-for-each")
PY
done
# A negative tolerance is refused with a clear message.
if "$FFVO" eval "$B/groundtruth.tum" "$B/ORB-SLAM.tum" --rpe-tol -1 > "$T/err.out" 2>&1; then
  echo "--rpe-tol -1 accepted"; exit 1
fi
grep -q -- "--rpe-tol" "$T/err.out" || { echo "no --rpe-tol error message"; cat "$T/err.out"; exit 1; }
