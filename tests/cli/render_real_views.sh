#!/bin/bash
# Issue 19: the top, chase and orbit views of a real monocular run (the first 48 KITTI 07 frames
# through the shipped model, whose map spans a fraction of a unit) frame the content: the cloud
# covers a good part of each image and the camera frustums do not fill it; the scale bar and
# legend say "units" for a run without --camera-height and metres when the manifest says so.
set -eu
FFVO="$1"
SRC="$(cd "$(dirname "$0")/../.." && pwd)"
. "$SRC/tests/common/needs_shared.sh"
needs_shared "$2" data/real/kitti07_frames_0000_0159/poses.txt
PY=/usr/bin/python3
"$PY" -c "import cv2, numpy" 2> /dev/null \
  || { echo "FAIL: $PY has no cv2 / numpy (Debian python3-opencv; tools/install_deps.sh)" >&2; exit 1; }
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
"$FFVO" run "$2/data/real/kitti07_frames_0000_0159" --end 48 --model "$SRC/models/ffvo_small_int8.ffvo" \
  --width 224 --chunk 24 --overlap 12 --conf 0.03 --render-size 320x240 --out "$TMP/run" > "$TMP/run.log" 2>&1 \
  || { cat "$TMP/run.log"; exit 1; }
for v in top chase orbit; do
  "$FFVO" render --cloud "$TMP/run/map.ply" --traj "$TMP/run/poses_kitti.txt" --view $v --color height \
    --no-legend --width 480 --height 270 --out "$TMP/$v.png" | tee "$TMP/$v.log"
  grep -q "lengths in units" "$TMP/$v.log" || { echo "FAIL: $v: a run without metric scale is not in units"; exit 1; }
done
# Frustums are the trajectory colour lightened (draw_lists.cpp): (255, 197, 127); the background
# is (18, 18, 24). Bounds are loose on purpose: before issue 19 the orbit frustums covered
# 14 % of the orbit image and the cloud under 3 % of every view.
"$PY" - "$TMP" <<'PYEOF'
import sys, cv2, numpy as np
ok = True
for v, min_cloud in (("top", 0.06), ("chase", 0.05), ("orbit", 0.05)):
    img = cv2.imread(f"{sys.argv[1]}/{v}.png")[:, :, ::-1].astype(int)
    bg = (abs(img - [18, 18, 24]).sum(axis=2) <= 6)
    grid = (abs(img - [52, 54, 64]).sum(axis=2) <= 6)
    frustum = (abs(img - [255, 197, 127]).sum(axis=2) <= 6)
    traj = (abs(img - [255, 140, 0]).sum(axis=2) <= 6)
    cloud = ~(bg | grid | frustum | traj)
    fc, ff = cloud.mean(), frustum.mean()
    print(f"{v}: cloud {fc:.3f} of the image, frustums {ff:.4f}")
    if fc < min_cloud:
        print(f"FAIL: {v}: the cloud covers {fc:.3f} of the image (< {min_cloud}): not framed"); ok = False
    if ff > 0.02:
        print(f"FAIL: {v}: frustums cover {ff:.3f} of the image (> 0.02): not sized to the scene"); ok = False
sys.exit(0 if ok else 1)
PYEOF
# Units from the run's manifest ("metres" after --camera-height) and from --metric / --units.
sed -i 's/"units": "arbitrary"/"units": "metres"/' "$TMP/run/manifest.json"
"$FFVO" render --cloud "$TMP/run/map.ply" --width 320 --height 180 --out "$TMP/m.png" | grep -q "lengths in metres"
"$FFVO" render --cloud "$TMP/run/map.ply" --units units --width 320 --height 180 --out "$TMP/u.png" | grep -q "lengths in units"
"$FFVO" render --traj "$TMP/run/poses_kitti.txt" --metric --width 320 --height 180 --out "$TMP/t.png" | grep -q "lengths in metres"
if "$FFVO" render --cloud "$TMP/run/map.ply" --units feet --out "$TMP/x.png" 2> "$TMP/err"; then
  echo "FAIL: --units feet accepted"; exit 1
fi
grep -q "units must be" "$TMP/err"
test ! -e "$TMP/x.png"
echo ok
