#!/usr/bin/env bash
# `ffvo run` on a real dash-camera mp4 (H.264, 960x540, 25 fps; issue 20 §1), end to end with the
# shipped int8 model and its own defaults: the video source decodes it, and poses (one per
# selected frame, all finite), the fused map, the top-down render and the manifest are written
# with no error. Short: the first 36 frames (two chunks of the model's 24 / 12).
set -euo pipefail
ffvo=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
. "$src/tests/common/needs_shared.sh"
needs_shared "$2" data/real/dashcam_udacity_solidWhiteRight.mp4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
"$ffvo" run "$2/data/real/dashcam_udacity_solidWhiteRight.mp4" --model "$src/models/ffvo_small_int8.ffvo" \
  --out "$tmp/run" --end 36 --threads 2 --render-size 640x480 2> "$tmp/log" || { cat "$tmp/log"; fail "ffvo run failed"; }
grep -q "video .*(221 frames at 25" "$tmp/log" || { cat "$tmp/log"; fail "the video source did not report 221 frames at 25 fps"; }
grep -q "settings: width 224 (from the model)" "$tmp/log" || fail "not the model's width"
for f in poses_kitti.txt poses_tum.txt map.ply map_topdown.png manifest.json postopt.json; do
  [ -s "$tmp/run/$f" ] || fail "missing output $f"
done
[ "$(wc -l < "$tmp/run/poses_kitti.txt")" = 36 ] || fail "poses_kitti.txt should have 36 lines"
grep -qiE "nan|inf" "$tmp/run/poses_kitti.txt" && fail "non-finite poses"
grep -q '"network_input": "224x126"' "$tmp/run/manifest.json" || fail "960x540 should run at 224x126"
pts=$(sed -n 's/^ *"map_points": \([0-9]*\).*/\1/p' "$tmp/run/manifest.json")
[ "${pts:-0}" -gt 100 ] || fail "map has ${pts:-no} points"
head -c 8 "$tmp/run/map_topdown.png" | od -An -tx1 | grep -q "89 50 4e 47" || fail "map_topdown.png is not a PNG"
grep -qi "error" "$tmp/log" && { cat "$tmp/log"; fail "errors in the log"; }
echo ok
