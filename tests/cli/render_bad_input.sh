#!/bin/bash
# ffvo render on bad input: a clear error naming the problem, exit code 1, and no PNG written
# (never a black image presented as success).
set -u
FFVO="$1"
DATA="$(cd "$(dirname "$0")/../data/viewer" && pwd)"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
fail=0

expect_error() {  # expect_error "message fragment" args...
  local want="$1"; shift
  local out
  out="$("$FFVO" render --out "$TMP/x.png" "$@" 2>&1)"
  local rc=$?
  if [ $rc -ne 1 ]; then echo "FAIL: exit $rc (want 1) for: $*"; echo "$out"; fail=1; fi
  if ! grep -qF -- "$want" <<<"$out"; then echo "FAIL: message lacks '$want' for: $*"; echo "$out"; fail=1; fi
  if [ -e "$TMP/x.png" ]; then echo "FAIL: a PNG was written for: $*"; fail=1; rm -f "$TMP/x.png"; fi
}

expect_error "the cloud has no points" --cloud "$DATA/empty.ply"
expect_error "point 1 is not finite" --cloud "$DATA/nonfinite.ply"
expect_error "malformed_line3.kitti:3:" --traj "$DATA/malformed_line3.kitti"
expect_error "the view contains nothing" --cloud "$DATA/behind.ply" --traj "$DATA/straight.kitti" --view chase --no-trajectories
expect_error "does_not_exist.ply" --cloud "$DATA/does_not_exist.ply"
expect_error "frame 7 is past" --traj "$DATA/straight.kitti" --view chase --frame 7
expect_error "unknown colour mode" --traj "$DATA/straight.kitti" --color purple
expect_error "--out FILE.png is required" --traj "$DATA/straight.kitti" --out ""
exit $fail
