#!/bin/bash
# ffvo map lod (issue 19 §1, §4): a LOD folder from a streamed binary PLY, a PCD, a run folder
# and `ffvo run --lod`; rebuilds byte-identical and replace the old folder whole; bad input (a
# missing file, a run folder without map.ply, a damaged PLY, an output folder holding something
# else) is one message naming the file, exit 1, nothing written and no temporaries left.
set -euo pipefail
FFVO="$1"
SRC="$(cd "$(dirname "$0")/../.." && pwd)"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$FFVO" render --gt "$SRC/tests/data/viewer/straight.kitti" --synth-points 200000 --save-cloud "$TMP/street.ply" \
  --out "$TMP/street.png" --width 320 --height 180 > "$TMP/log" 2>&1 || { cat "$TMP/log"; fail "render"; }

# A binary PLY: streamed, the default output next to it, every figure printed.
"$FFVO" map lod "$TMP/street.ply" --grid 64 --leaf-points 5000 > "$TMP/a.log" 2>&1 || { cat "$TMP/a.log"; fail "map lod"; }
cat "$TMP/a.log"
for f in lod.json hierarchy.bin points.bin; do test -s "$TMP/street.lod/$f" || fail "no street.lod/$f"; done
grep -q "(streamed)" "$TMP/a.log" || fail "a binary PLY was not streamed"
grep -q "lod: 200000 points, [0-9]* nodes, [0-9]* levels, [0-9.]* MiB on disk" "$TMP/a.log" || fail "no figures line"
grep -q "peak RSS [0-9]* MiB" "$TMP/a.log" || fail "no peak RSS"
grep -q '"points": 200000' "$TMP/street.lod/lod.json" || fail "lod.json point count"
[ "$(stat -c %s "$TMP/street.lod/points.bin")" -eq 3200000 ] || fail "points.bin is not 16 bytes a point"

# Out of core (many pieces) and in memory store the same points; two builds are byte-identical.
"$FFVO" map lod "$TMP/street.ply" --out "$TMP/small_mem" --grid 64 --leaf-points 5000 --memory-points 20000 --quiet
"$FFVO" map lod "$TMP/street.ply" --out "$TMP/small_mem2" --grid 64 --leaf-points 5000 --memory-points 20000 --quiet
for f in lod.json hierarchy.bin points.bin; do cmp "$TMP/small_mem/$f" "$TMP/small_mem2/$f" || fail "rebuild differs: $f"; done
[ "$(stat -c %s "$TMP/small_mem/points.bin")" -eq 3200000 ] || fail "out-of-core build lost points"
# Rebuilding over an existing LOD folder replaces it whole (other options: another tree), no leftovers.
"$FFVO" map lod "$TMP/street.ply" --out "$TMP/small_mem" --grid 16 --leaf-points 1000 --quiet
grep -q '"grid": 16' "$TMP/small_mem/lod.json" || fail "the old folder was not replaced"
ls "$TMP" > "$TMP/listing"
if grep -q lodtmp "$TMP/listing"; then cat "$TMP/listing"; fail "temporaries left"; fi

# A PCD (read whole through Open3D).
"$FFVO" render --gt "$SRC/tests/data/viewer/straight.kitti" --synth-points 5000 --save-cloud "$TMP/small.pcd" \
  --out "$TMP/small.png" --width 160 --height 90 > /dev/null 2>&1
"$FFVO" map lod "$TMP/small.pcd" > "$TMP/pcd.log" 2>&1 || { cat "$TMP/pcd.log"; fail "map lod of a PCD"; }
grep -q "lod: 5000 points" "$TMP/pcd.log" || { cat "$TMP/pcd.log"; fail "PCD point count"; }
test -s "$TMP/small.lod/points.bin" || fail "no small.lod"

# A run: `ffvo run --lod` builds RUN_DIR/lod; `ffvo map lod RUN_DIR` rebuilds it from map.ply.
"$FFVO" synth --out "$TMP/seq" --seed 3 --split test --frames 24 --width 224 --height 70 --supersample 1 > /dev/null
"$FFVO" convert "$SRC/tests/data/golden/tiny_ffvo.safetensors" --out "$TMP/tiny.ffvo" --precision int8 > /dev/null
"$FFVO" run "$TMP/seq" --model "$TMP/tiny.ffvo" --width 224 --chunk 12 --overlap 6 --threads 2 --conf 0 \
  --no-edge-filter --no-loops --lod --out "$TMP/run" > "$TMP/run.log" 2>&1 || { cat "$TMP/run.log"; fail "run --lod"; }
grep -q "map: $TMP/run/lod (" "$TMP/run.log" || { cat "$TMP/run.log"; fail "run --lod said nothing"; }
test -s "$TMP/run/lod/points.bin" || fail "run --lod wrote no lod/"
grep -q '"lod_s"' "$TMP/run/manifest.json" || fail "manifest lacks the LOD time"
points=$(grep -o '"points": [0-9]*' "$TMP/run/lod/lod.json")
"$FFVO" map lod "$TMP/run" > "$TMP/rerun.log" 2>&1 || { cat "$TMP/rerun.log"; fail "map lod RUN_DIR"; }
grep -q "$TMP/run/map.ply -> $TMP/run/lod" "$TMP/rerun.log" || { cat "$TMP/rerun.log"; fail "map lod RUN_DIR paths"; }
grep -q "$points" "$TMP/run/lod/lod.json" || fail "run folder rebuild: another point count"

# Bad input: exit 1, the file named, nothing written.
expect_error() {  # expect_error "message fragment" OUT_DIR args...
  local want="$1" out_dir="$2"
  shift 2
  local msg rc=0
  msg="$("$FFVO" map lod "$@" 2>&1)" || rc=$?
  [ "$rc" -eq 1 ] || { echo "$msg"; fail "exit $rc (want 1) for: $*"; }
  grep -qF -- "$want" <<<"$msg" || { echo "$msg"; fail "message lacks '$want' for: $*"; }
  if [ -n "$out_dir" ] && [ -e "$out_dir" ]; then fail "$out_dir was written for: $*"; fi
  ls "$TMP" > "$TMP/listing"
  if grep -q lodtmp "$TMP/listing"; then fail "temporaries left for: $*"; fi
}
expect_error "$TMP/missing.ply: no such file" "$TMP/missing.lod" "$TMP/missing.ply"
mkdir "$TMP/norun"
expect_error "$TMP/norun: a folder without map.ply" "$TMP/norun/lod" "$TMP/norun"
head -c 100000 "$TMP/street.ply" > "$TMP/cut.ply"
expect_error "$TMP/cut.ply: truncated" "$TMP/cut.lod" "$TMP/cut.ply"
echo "not a cloud" > "$TMP/notes.txt"
expect_error "$TMP/notes.txt: not a .ply or .pcd" "$TMP/notes.lod" "$TMP/notes.txt"
mkdir "$TMP/precious"
echo keep > "$TMP/precious/mine.txt"
expect_error "$TMP/precious: exists and is not a LOD folder" "" "$TMP/street.ply" --out "$TMP/precious"
[ "$(ls "$TMP/precious")" = "mine.txt" ] && [ "$(cat "$TMP/precious/mine.txt")" = keep ] || fail "precious/ was touched"
# Usage errors: exit 2.
rc=0
"$FFVO" map > /dev/null 2>&1 || rc=$?
[ "$rc" -eq 2 ] || fail "ffvo map without lod INPUT: exit $rc (want 2)"
echo "map_lod: ok"
