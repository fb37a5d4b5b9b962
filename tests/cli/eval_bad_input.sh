#!/bin/bash
# ffvo eval refuses bad trajectories with a clear error naming the file (and line), exit code 1,
# and never prints a result for a silently shortened trajectory.
# usage: eval_bad_input.sh FFVO_BINARY SHARED_DIR
set -uo pipefail
FFVO=$1; SHARED=$2
. "$(dirname "$0")/../common/needs_shared.sh"
needs_shared "$SHARED" data
D=$SHARED/data/evo_test_data/test/data
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
fail=0
expect_error() {  # name, expected substring, command...
  local name=$1 want=$2; shift 2
  "$@" > "$T/out" 2> "$T/err"; local rc=$?
  if [ $rc -ne 1 ] || ! grep -qF -- "$want" "$T/err" || grep -q "APE" "$T/out"; then
    echo "FAIL $name: rc=$rc, stderr: $(cat "$T/err")"; fail=1
  else
    echo "ok   $name: $(cat "$T/err")"
  fi
}
head -100 "$D/KITTI_00_gt.txt" > "$T/gt.txt"
{ head -49 "$D/KITTI_00_gt.txt"; echo "1 0 0 0 0 1 0 0 0 0 1"; sed -n 51,100p "$D/KITTI_00_gt.txt"; } > "$T/short_line.txt"
{ head -9 "$D/KITTI_00_gt.txt"; echo "1 0 0 nan 0 1 0 0 0 0 1 0"; sed -n 11,100p "$D/KITTI_00_gt.txt"; } > "$T/nan.txt"
{ head -9 "$D/KITTI_00_gt.txt"; echo "1 0 0 1e999 0 1 0 0 0 0 1 0"; sed -n 11,100p "$D/KITTI_00_gt.txt"; } > "$T/inf.txt"
{ head -20 "$D/KITTI_00_gt.txt"; echo "1 0 0 zero 0 1 0 0 0 0 1 0"; } > "$T/word.txt"
head -99 "$D/KITTI_00_gt.txt" > "$T/99.txt"
{ head -5 "$D/fr2_desk_ORB.txt"; echo "1311868164.5 1 2 3 0 0 0"; } > "$T/tum7.txt"
{ sed -n 2p "$D/fr2_desk_ORB.txt"; sed -n 1p "$D/fr2_desk_ORB.txt"; } > "$T/tum_back.txt"
printf '1 0 0 0 1 0 0 0\n' > "$T/tum_far.txt"   # timestamp 1 s: nothing within 0.01 s of the ground truth
expect_error "wrong field count" "short_line.txt:50: expected 12 numbers" "$FFVO" eval "$T/gt.txt" "$T/short_line.txt"
expect_error "nan value" "nan.txt:10: field 4 is not finite" "$FFVO" eval "$T/gt.txt" "$T/nan.txt"
expect_error "overflow to inf" "inf.txt:10: field 4 is not finite" "$FFVO" eval "$T/gt.txt" "$T/inf.txt"
expect_error "not a number" "word.txt:21: field 4 is not a number" "$FFVO" eval "$T/gt.txt" "$T/word.txt"
expect_error "length mismatch" "99.txt has 99 (KITTI files carry no timestamps" "$FFVO" eval "$T/gt.txt" "$T/99.txt"
expect_error "missing file" "$T/none.txt: cannot open" "$FFVO" eval "$T/gt.txt" "$T/none.txt"
expect_error "TUM field count" "tum7.txt:6: expected 8 numbers" "$FFVO" eval "$D/fr2_desk_groundtruth.txt" "$T/tum7.txt" --format tum
expect_error "TUM time going back" "tum_back.txt:2: timestamp" "$FFVO" eval "$D/fr2_desk_groundtruth.txt" "$T/tum_back.txt" --format tum
expect_error "no matching stamps" "tum_far.txt: found no matching timestamps" "$FFVO" eval "$D/fr2_desk_groundtruth.txt" "$T/tum_far.txt" --format tum
expect_error "timestamps on one side" "one trajectory has timestamps" "$FFVO" eval "$T/gt.txt" "$D/fr2_desk_ORB.txt" --est-format tum --ref-format kitti
"$FFVO" eval "$T/gt.txt" "$T/gt.txt" --bogus > /dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || { echo "FAIL unknown flag: rc=$rc (want 2)"; fail=1; }
exit $fail
