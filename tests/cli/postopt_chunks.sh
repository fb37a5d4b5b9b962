#!/bin/bash
# ffvo simulate writes a chunk folder; ffvo postopt re-runs the back end alone from it and gets
# the same poses; damaged, truncated or missing chunk files and a broken manifest are clear errors
# naming the file (exit 1), never a shortened result.
# usage: postopt_chunks.sh FFVO_BINARY SHARED_DIR
set -uo pipefail
FFVO=$1; SHARED=$2
. "$(dirname "$0")/../common/needs_shared.sh"
needs_shared "$SHARED" data
GT=$SHARED/data/kitti_odom_eval/dataset/kitti_odom/gt_poses/04.txt
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
fail=0
"$FFVO" simulate --gt "$GT" --out "$T/c" --chunk-size 60 --overlap 30 --run > "$T/sim.out" 2>&1 \
  || { echo "FAIL simulate: $(cat "$T/sim.out")"; exit 1; }
test -s "$T/c/manifest.json" && test -s "$T/c/chunk_000008.ffc" || { echo "FAIL: chunk folder incomplete"; ls "$T/c"; exit 1; }
"$FFVO" postopt "$T/c" --gt "$GT" --out "$T/p" --quiet > "$T/po.out" 2>&1 || { echo "FAIL postopt: $(cat "$T/po.out")"; exit 1; }
grep -q "ATE (Sim3-aligned)" "$T/po.out" || { echo "FAIL: no ATE line"; fail=1; }
[ "$(wc -l < "$T/p/poses_kitti.txt")" -eq 271 ] || { echo "FAIL: poses_kitti.txt does not have 271 lines"; fail=1; }
[ "$(wc -l < "$T/p/odometry_kitti.txt")" -eq 271 ] || { echo "FAIL: odometry_kitti.txt does not have 271 lines"; fail=1; }
cmp -s "$T/p/poses_kitti.txt" "$T/c/postopt/poses_kitti.txt" || { echo "FAIL: postopt re-run differs from the simulate run"; fail=1; }
grep -q '"chunks"' "$T/p/chunk_sim3.json" || { echo "FAIL: no chunk_sim3.json"; fail=1; }
echo "ok   postopt re-run from the chunk folder reproduces the poses: $(cat "$T/po.out" | tail -1)"

expect_error() {  # name, folder, expected substring
  local name=$1 dir=$2 want=$3
  "$FFVO" postopt "$dir" --quiet --out "$T/bad_out" > "$T/out" 2> "$T/err"; local rc=$?
  if [ $rc -ne 1 ] || ! grep -qF -- "$want" "$T/err" || [ -e "$T/bad_out/poses_kitti.txt" ]; then
    echo "FAIL $name: rc=$rc, stderr: $(cat "$T/err")"; fail=1
  else
    echo "ok   $name: $(cat "$T/err" | tail -1)"
  fi
  rm -rf "$T/bad_out"
}
fresh() { rm -rf "$T/d"; cp -r "$T/c" "$T/d"; }
fresh; printf '\x5a' | dd of="$T/d/chunk_000003.ffc" bs=1 seek=3000 conv=notrunc status=none
expect_error "flipped byte" "$T/d" "chunk_000003.ffc: section"
fresh; truncate -s 2000 "$T/d/chunk_000005.ffc"
expect_error "truncated chunk" "$T/d" "chunk_000005.ffc: size 2000 bytes differs"
fresh; rm "$T/d/chunk_000002.ffc"
expect_error "missing chunk" "$T/d" "chunk_000002.ffc: listed in manifest.json but missing"
fresh; echo '{"format": "ffvo-chunks", ' > "$T/d/manifest.json"
expect_error "broken manifest" "$T/d" "manifest.json"
fresh; rm "$T/d/manifest.json"
expect_error "no manifest" "$T/d" "manifest.json: cannot open chunk manifest"
exit $fail
