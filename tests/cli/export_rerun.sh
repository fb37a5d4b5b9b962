#!/usr/bin/env bash
# The Rerun recording (issue 18 §4): `ffvo run --depth` on a small synthetic drive, then
# tools/export_rerun.py, then the recording read back with the Rerun SDK's own .rrd reader:
# the entity paths, one camera pose + pinhole + image + aligned point map per frame on the
# `frame` timeline, and the static trajectory and map with the run's point count. The SDK lives
# in a venv made here on first use (BUILD/rerun-venv, tools/requirements-rerun.txt, from PyPI);
# where PyPI cannot be reached the test fails under CI (CI=true) and is skipped elsewhere.
set -euo pipefail
ffvo=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$(dirname "$ffvo")/.." && pwd)
venv=$build/rerun-venv
fail() { echo "FAIL: $*" >&2; exit 1; }
if ! "$venv/bin/python" -c "import rerun, PIL" 2> /dev/null; then
  if ! { python3 -m venv "$venv" && "$venv/bin/pip" install -q -r "$src/tools/requirements-rerun.txt"; } > "$build/rerun-venv.log" 2>&1; then
    [ "${CI:-}" = true ] && fail "could not make the rerun-sdk venv (see $build/rerun-venv.log)"
    echo "SKIPPED: rerun-sdk not installable here (see $build/rerun-venv.log)"
    exit 77
  fi
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
"$ffvo" synth --out seq --seed 11 --split test --frames 24 --width 448 --height 134 --supersample 1 > /dev/null
"$ffvo" run seq --model "$src/models/ffvo_small_int8.ffvo" --chunk 16 --overlap 8 --threads 2 --quiet --no-loops \
  --out run --depth
"$venv/bin/python" "$src/tools/export_rerun.py" run out.rrd
"$venv/bin/python" - <<'PY'
import sys
from rerun.chunk import RrdReader
def fail(m): print("FAIL:", m, file=sys.stderr); sys.exit(1)
rows, static, cols = {}, {}, {}
for c in RrdReader("out.rrd").stream():
    p = c.entity_path
    names = [n for n in c.to_record_batch().schema.names if ":" in n]
    for n in names:
        key = (p, n)
        rows[key] = rows.get(key, 0) + c.num_rows
        static[key] = c.is_static
    if p == "/world/map" and "Points3D:positions" in names:
        cols["map"] = c.to_record_batch().column("Points3D:positions")
want = {("/world/camera", "Transform3D:translation"): 24, ("/world/camera", "Pinhole:image_from_camera"): 24,
        ("/world/camera/image", "Image:buffer"): 24, ("/world/frame_points", "Points3D:positions"): 24}
for k, n in want.items():
    if rows.get(k) != n: fail(f"{k}: {rows.get(k)} rows, want {n} (have {sorted(rows)})")
    if static[k]: fail(f"{k}: static, want the frame timeline")
for k in (("/world/trajectory", "LineStrips3D:strips"), ("/world/map", "Points3D:positions")):
    if k not in rows or not static[k]: fail(f"{k}: missing or not static")
n_map = len(cols["map"][0])
with open("run/map.ply", "rb") as f:
    head = f.read(400).decode("ascii", "replace")
n_ply = int(head.split("element vertex ")[1].split()[0])
if n_map != n_ply: fail(f"map: {n_map} points in the recording, {n_ply} in map.ply")
print(f"ok: 24 frames on the timeline, map {n_map} points, entities {sorted({p for p, _ in rows})}")
PY
# Bad input: a folder that is not a run.
set +e
out=$("$venv/bin/python" "$src/tools/export_rerun.py" seq bad.rrd 2>&1); rc=$?
set -e
[ $rc -ne 0 ] && grep -q "not an ffvo run folder" <<<"$out" || fail "a non-run folder was not refused: $out"
[ ! -e bad.rrd ] || fail "bad.rrd was written"
echo "ok: a folder that is not a run is refused"
