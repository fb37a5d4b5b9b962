#!/usr/bin/env bash
# The COLMAP export read by the real COLMAP (Debian's colmap package, tools/install_deps.sh):
# `ffvo run --colmap-text` on a small synthetic drive with the shipped model, then
# `colmap model_analyzer` on the binary model and a `model_converter` round trip BIN -> TXT ->
# BIN -> TXT. The TXT that COLMAP writes must hold exactly the run's poses (poses_kitti.txt,
# inverted into COLMAP's world-to-camera convention), intrinsics (intrinsics.json, +0.5 for
# COLMAP's pixel centres), image names (the input files) and point count. Then bad input:
# --camera-height <= 0, inconsistent --intrinsics, an export into a folder holding another run -
# each a clear error, a non-zero exit and nothing written. Without colmap the test fails under
# CI (CI=true) and is skipped elsewhere.
set -euo pipefail
ffvo=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
if ! command -v colmap > /dev/null; then
  if [ "${CI:-}" = true ]; then echo "FAIL: colmap is not installed (tools/install_deps.sh installs it)" >&2; exit 1; fi
  echo "SKIPPED: needs colmap (apt-get install colmap, or tools/install_deps.sh)"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
export QT_QPA_PLATFORM=offscreen  # colmap links Qt; no display is needed or wanted

"$ffvo" synth --out "$tmp/seq" --seed 11 --split test --frames 40 --width 448 --height 134 --supersample 1 > /dev/null
args=(--model "$src/models/ffvo_small_int8.ffvo" --width 224 --chunk 16 --overlap 8 --conf 0.03 --threads 2 --quiet)
"$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/run" --colmap-text --no-loops
m=$tmp/run/sparse/0
for f in cameras.bin images.bin points3D.bin cameras.txt images.txt points3D.txt; do
  [ -s "$m/$f" ] || fail "missing $m/$f"
done
[ -s "$tmp/run/intrinsics.json" ] || fail "missing intrinsics.json"

colmap model_analyzer --path "$m" > "$tmp/analyzer.txt" 2>&1 || { cat "$tmp/analyzer.txt"; fail "model_analyzer refused the model"; }
grep -q "Registered images: 40" "$tmp/analyzer.txt" || { cat "$tmp/analyzer.txt"; fail "model_analyzer: not 40 images"; }
mkdir -p "$tmp/t1" "$tmp/b2" "$tmp/t2"
colmap model_converter --input_path "$m" --output_path "$tmp/t1" --output_type TXT > /dev/null 2>&1 || fail "BIN -> TXT"
colmap model_converter --input_path "$tmp/t1" --output_path "$tmp/b2" --output_type BIN > /dev/null 2>&1 || fail "TXT -> BIN"
colmap model_converter --input_path "$tmp/b2" --output_path "$tmp/t2" --output_type TXT > /dev/null 2>&1 || fail "BIN -> TXT again"

/usr/bin/python3 - "$tmp" "$tmp/analyzer.txt" <<'PY' || fail "COLMAP's model differs from the run"
import json, math, os, re, sys
tmp, analyzer = sys.argv[1], sys.argv[2]
run = os.path.join(tmp, "run")
def rows(path):
    return [l.split() for l in open(path) if l.strip() and not l.startswith("#")]
def read_txt(d):
    cams = {int(r[0]): (r[1], int(r[2]), int(r[3]), [float(x) for x in r[4:]]) for r in rows(d + "/cameras.txt")}
    lines = [l for l in open(d + "/images.txt") if not l.startswith("#")]
    ims = {}
    for i in range(0, len(lines), 2):
        r = lines[i].split()
        obs = lines[i + 1].split()
        ims[r[9]] = (int(r[0]), [float(x) for x in r[1:8]], int(r[8]), len(obs) // 3)
    pts = {int(r[0]): [float(x) for x in r[1:4]] + [int(x) for x in r[4:7]] for r in rows(d + "/points3D.txt")}
    return cams, ims, pts
c1, i1, p1 = read_txt(tmp + "/t1")
for name, v in read_txt(run + "/sparse/0")[1].items():  # what we wrote == what COLMAP read
    assert all(abs(a - b) <= 1e-12 * max(1, abs(a)) for a, b in zip(v[1], i1[name][1])) and v[2:] == i1[name][2:], name
c2, i2, p2 = read_txt(tmp + "/t2")
ours_c, ours_i, ours_p = read_txt(run + "/sparse/0")
assert (c1, i1, p1) == (c2, i2, p2), "TXT -> BIN -> TXT changed the model"
assert len(p1) == len(ours_p) > 100, f"points: COLMAP {len(p1)}, ours {len(ours_p)}"
m = re.search(r"Points: (\d+)", open(analyzer).read())
assert m and int(m.group(1)) == len(ours_p), "model_analyzer point count"
for pid, v in ours_p.items():
    w = p1[pid]
    assert v[3:] == w[3:] and all(abs(a - b) <= 1e-9 * max(1, abs(a)) for a, b in zip(v[:3], w[:3])), f"point {pid}"
# Intrinsics: one PINHOLE camera with the run's values (+0.5 for COLMAP's pixel centres).
k = json.load(open(run + "/intrinsics.json"))["camera"]
assert list(c1) == [1] and c1[1][0] == "PINHOLE" and c1[1][1:3] == (k["width"], k["height"]), c1
want = [k["fx"], k["fy"], k["cx"] + 0.5, k["cy"] + 0.5]
assert all(abs(a - b) < 1e-9 * abs(b) for a, b in zip(c1[1][3], want)), (c1[1][3], want)
# Poses: poses_kitti.txt (camera-to-world) in COLMAP's world-to-camera convention.
frames = json.load(open(run + "/run_frames.json"))["frames"]
assert sorted(frames) == sorted(os.listdir(tmp + "/seq/image_2")), "image names are not the input files"
assert sorted(i1) == sorted(frames)
def quat_to_R(w, x, y, z):
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
for f, line in zip(frames, open(run + "/poses_kitti.txt")):
    P = [float(x) for x in line.split()]
    R = [[P[4 * r + c] for c in range(3)] for r in range(3)]
    C = [P[3], P[7], P[11]]
    Rcw = [[R[c][r] for c in range(3)] for r in range(3)]
    tcw = [-sum(Rcw[r][c] * C[c] for c in range(3)) for r in range(3)]
    q = i1[f][1]
    Rq = quat_to_R(*q[:4])
    err_R = max(abs(Rq[r][c] - Rcw[r][c]) for r in range(3) for c in range(3))
    err_t = max(abs(q[4 + r] - tcw[r]) for r in range(3))
    scale = max(1.0, max(abs(x) for x in tcw))
    # Rotations: the quaternion of a rotation written to 17 digits, so 1e-6 (orthonormality).
    assert err_R < 1e-6 and err_t < 1e-9 * scale, f"{f}: pose differs (R {err_R:g}, t {err_t:g})"
print(f"ok: {len(i1)} images, {len(p1)} points, camera {c1[1]}")
PY

# Re-exporting into the run itself replaces its own model; --camera-per chunk gives one per chunk.
"$ffvo" export colmap "$tmp/run" --camera-per chunk --quiet
chunks=$(grep -o '"kind": "chunk"' "$tmp/run/chunks/manifest.json" | wc -l)
# (Captured first: with pipefail, grep -q closing the pipe early would fail colmap with SIGPIPE.)
analysis=$(colmap model_analyzer --path "$m" 2>&1)
grep -q "Cameras: $chunks" <<<"$analysis" || fail "--camera-per chunk: not $chunks cameras: $analysis"

# Bad input: clear message, exit code, nothing written.
expect_fail() {  # code pattern command...
  local code=$1 pat=$2; shift 2
  set +e; out=$("$@" 2>&1); rc=$?; set -e
  [ $rc = "$code" ] || fail "expected exit $code, got $rc: $*: $out"
  echo "$out" | grep -q -- "$pat" || fail "message lacks '$pat': $out"
}
expect_fail 1 "camera-height" "$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/h0" --camera-height 0
expect_fail 1 "camera-height" "$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/h1" --camera-height -1.65
[ ! -e "$tmp/h0" ] && [ ! -e "$tmp/h1" ] || fail "a refused --camera-height left an output folder"
expect_fail 1 "principal point" "$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/k1" --intrinsics 300,300,900,60
expect_fail 1 "four numbers" "$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/k2" --intrinsics 300,300,200
expect_fail 1 "positive" "$ffvo" export colmap "$tmp/run" --out "$tmp/k3" --intrinsics -300,300,200,60
printf 'P1: 1 2 3\n' > "$tmp/calib.txt"
expect_fail 1 "calib.txt: no P2: or P0:" "$ffvo" export colmap "$tmp/run" --out "$tmp/k4" --intrinsics "$tmp/calib.txt"
[ ! -e "$tmp/k1" ] && [ ! -e "$tmp/k2" ] && [ ! -e "$tmp/k3/sparse" ] && [ ! -e "$tmp/k4/sparse" ] ||
  fail "refused intrinsics left output behind"
# Another run's folder, and a sparse/0 that is not this run's export.
"$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/other" --no-map --no-loops
expect_fail 1 "holds another run" "$ffvo" export colmap "$tmp/run" --out "$tmp/other"
[ ! -e "$tmp/other/sparse" ] || fail "an export into another run wrote sparse/"
mkdir -p "$tmp/foreign/sparse/0" && echo x > "$tmp/foreign/sparse/0/cameras.bin"
expect_fail 1 "not an export of" "$ffvo" export colmap "$tmp/run" --out "$tmp/foreign"
[ "$(cat "$tmp/foreign/sparse/0/cameras.bin")" = x ] || fail "a foreign model was overwritten"
[ -z "$(ls -A "$tmp/foreign/sparse" | grep -v '^0$')" ] || fail "temporaries left in $tmp/foreign/sparse"
echo "export_colmap: ok"
