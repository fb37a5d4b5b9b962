#!/bin/bash
# ffvo eval reproduces evo's saved APE/RPE statistics (KITTI 00, ORB-SLAM2) and the KITTI devkit's
# stats for the ORB-SLAM2 run of 00 (renamed 11); writes a JSON and a PNG plot.
# usage: eval_matches_evo.sh FFVO_BINARY SHARED_DIR
set -euo pipefail
FFVO=$1; SHARED=$2
. "$(dirname "$0")/../common/needs_shared.sh"
needs_shared "$SHARED" data
D=$SHARED/data/evo_test_data/test/data
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
unzip -q "$D/res_files/orb_ape.zip" -d "$T/ape"
unzip -q "$D/res_files/orb_rpe.zip" -d "$T/rpe"
"$FFVO" eval "$D/KITTI_00_gt.txt" "$D/KITTI_00_ORB.txt" --align se3 --rpe-delta 10 --rpe-unit m \
  --json "$T/out.json" --plot "$T/plot.png" --devkit-dir "$T/devkit" > "$T/stdout"
test -s "$T/plot.png" || { echo "no plot written"; exit 1; }
head -c 8 "$T/plot.png" | od -An -c | grep -q "P   N   G" || { echo "plot is not a PNG"; exit 1; }
python3 - "$T" <<'PY'
import json, sys
t = sys.argv[1]
out = json.load(open(t + "/out.json"))
def close(a, b, what):
    if abs(a - b) > 1e-6 * abs(b):
        sys.exit(f"{what}: ffvo {a!r} vs evo {b!r}")
ape = json.load(open(t + "/ape/stats.json")); rpe = json.load(open(t + "/rpe/stats.json"))
for k in ("rmse", "mean", "median", "std", "min", "max", "sse"):
    close(out["ape"][k], ape[k], "APE " + k)
    close(out["rpe"][0]["trans_m"][k], rpe[k], "RPE " + k)
print("ffvo eval matches evo's saved results")
PY
DK=$SHARED/data/kitti_devkit_orbslam2_turtlezhong/devkit/cpp
"$FFVO" eval "$DK/data/odometry/poses/11.txt" "$DK/results/ORB/data/11.txt" --align none \
  --devkit-dir "$T/dk11" > /dev/null
cmp "$T/dk11/errors/seq.txt" "$DK/results/ORB/errors/11.txt"
cmp "$T/dk11/plot_error/seq_tl.txt" "$DK/results/ORB/plot_error/11_tl.txt"
cmp "$T/dk11/plot_error/seq_rs.txt" "$DK/results/ORB/plot_error/11_rs.txt"
echo "ffvo eval --devkit-dir matches the KITTI devkit's files for sequence 11"
