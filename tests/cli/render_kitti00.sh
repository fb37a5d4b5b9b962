#!/bin/bash
# ffvo render on the KITTI 00 ground truth (3.7 km) with a synthesized street cloud: top-down,
# chase and orbit views, every colour mode, a cloud round trip; each PNG must exist and the
# top-down one must be byte-identical across two runs (OSMesa llvmpipe is deterministic).
set -eu
FFVO="$1"
. "$(dirname "$0")/../common/needs_shared.sh"
needs_shared "$2" data/kitti_odom_eval/dataset/kitti_odom/gt_poses/00.txt
GT="$2/data/kitti_odom_eval/dataset/kitti_odom/gt_poses/00.txt"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
"$FFVO" render --gt "$GT" --synth-points 300000 --save-cloud "$TMP/c.ply" --width 800 --height 600 --out "$TMP/top.png"
"$FFVO" render --gt "$GT" --synth-points 300000 --width 800 --height 600 --out "$TMP/top2.png"
cmp "$TMP/top.png" "$TMP/top2.png"
"$FFVO" render --cloud "$TMP/c.ply" --gt "$GT" --color height --width 640 --height 360 --out "$TMP/h.png"
"$FFVO" render --cloud "$TMP/c.ply" --gt "$GT" --color confidence --view chase --frame 1000 --width 640 --height 360 --out "$TMP/chase.png"
"$FFVO" render --cloud "$TMP/c.ply" --gt "$GT" --color frame --view orbit --max-points 50000 --width 640 --height 360 --out "$TMP/orbit.png" | grep -q "level of detail"
# The streaming path: 40 frames of point maps ray cast in the synthetic street, fused, with
# per-frame aligned point maps exported.
head -40 "$GT" > "$TMP/gt40.txt"
"$FFVO" render --gt "$TMP/gt40.txt" --synth-stream --synth-width 128 --synth-height 40 --chunk 8 \
  --export-frames "$TMP/frames" --export-every 10 --save-cloud "$TMP/fused.ply" --width 320 --height 200 \
  --out "$TMP/fused.png" | grep -q "stream: 40 frames"
for k in 000000 000010 000020 000030; do test -s "$TMP/frames/frame_$k.ply"; done
test -s "$TMP/fused.ply"
for f in top h chase orbit fused; do
  test -s "$TMP/$f.png" || { echo "FAIL: $f.png missing"; exit 1; }
done
echo ok
