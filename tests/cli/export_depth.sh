#!/usr/bin/env bash
# Depth maps (issue 18 §4): `ffvo run --depth` on a small synthetic drive with the shipped model,
# once in the run's own units (float32 PFM) and once metric (--camera-height 1.65: 16-bit PNG in
# mm), read back with OpenCV. Checks: one depth and one confidence map per frame at the
# point-map resolution, depth.json's intrinsics and names, and that the two runs agree — the
# metric depth (mm / 1000) is the unit depth times the run's metric factor, pixel for pixel, to
# the millimetre rounding — so the files hold the point maps' own z, scaled as the run says.
# Then bad input: an export into a folder that holds another run.
set -euo pipefail
ffvo=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
py=/usr/bin/python3
if ! "$py" -c "import cv2" 2> /dev/null; then
  echo "FAIL: needs /usr/bin/python3 with cv2 (Debian python3-opencv; tools/install_deps.sh installs it)" >&2
  exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$ffvo" synth --out "$tmp/seq" --seed 11 --split test --frames 30 --width 448 --height 134 --supersample 1 > /dev/null
args=(--model "$src/models/ffvo_small_int8.ffvo" --chunk 16 --overlap 8 --threads 2 --quiet --no-loops --no-map)
"$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/u" --depth
"$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/m" --depth --camera-height 1.65

"$py" - "$tmp" <<'PY'
import json, sys, cv2, numpy as np
tmp = sys.argv[1]
def fail(m): print("FAIL:", m, file=sys.stderr); sys.exit(1)
u = json.load(open(f"{tmp}/u/depth/depth.json")); m = json.load(open(f"{tmp}/m/depth/depth.json"))
if u["format"] != "pfm_f32" or m["format"] != "png16_mm": fail(f"formats {u['format']} / {m['format']}")
rf = json.load(open(f"{tmp}/u/run_frames.json"))
if len(u["frames"]) != 30 or len(m["frames"]) != 30: fail("not one entry per frame")
W, H = u["width"], u["height"]
if u["intrinsics"] is None or not (u["intrinsics"]["fx"] > 0): fail("no intrinsics in depth.json")
factor = json.load(open(f"{tmp}/m/manifest.json"))["metric_scale"]["factor"]
worst, n = 0.0, 0
for fu, fm in zip(u["frames"], m["frames"]):
    if fu["image"] != fm["image"]: fail("frame names differ")
    du = cv2.imread(f"{tmp}/u/depth/{fu['depth']}", cv2.IMREAD_UNCHANGED)
    dm = cv2.imread(f"{tmp}/m/depth/{fm['depth']}", cv2.IMREAD_UNCHANGED)
    cu = cv2.imread(f"{tmp}/u/depth/{fu['confidence']}", cv2.IMREAD_UNCHANGED)
    for a, dt in ((du, np.float32), (dm, np.uint16), (cu, np.float32)):
        if a is None or a.shape != (H, W) or a.dtype != dt: fail(f"frame {fu['frame']}: bad map {None if a is None else (a.shape, a.dtype)}")
    if not (0 <= cu.min() and cu.max() <= 1): fail("confidence outside [0, 1]")
    both = (du > 0) & (dm > 0)
    if both.mean() < 0.3: fail(f"frame {fu['frame']}: only {both.mean():.2f} of pixels have a depth in both runs")
    err = np.abs(dm[both] / 1000.0 - du[both] * factor)
    worst = max(worst, float(err.max())); n += int(both.sum())
if worst > 0.0006: fail(f"metric depth != unit depth x factor: worst {worst:.5f} m")
print(f"ok: 30 frames {W}x{H}, {n} pixels compared, worst |mm/1000 - z*factor| {worst*1000:.3f} mm, factor {factor:.2f}")
PY

# Bad input: an export into another run's folder writes nothing there.
set +e
out=$("$ffvo" export depth "$tmp/u" --out "$tmp/m" 2>&1); rc=$?
set -e
[ $rc -ne 0 ] || fail "export into another run's folder succeeded"
grep -q "another run" <<<"$out" || fail "message lacks 'another run': $out"
[ ! -e "$tmp/m/.depth.tmp."* ] 2> /dev/null || fail "a temporary was left behind"
echo "ok: export into another run refused"
