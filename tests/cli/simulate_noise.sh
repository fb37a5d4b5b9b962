#!/usr/bin/env bash
# `ffvo simulate` with each noise model the back end does not assume (issue 16 §1) on KITTI 07:
# no crash, an evaluation written, and the damaged chunks reported by id (stderr, report.json).
set -euo pipefail
ffvo=$1
shared=${2:-}
src=$(cd "$(dirname "$0")/../.." && pwd)
. "$src/tests/common/needs_shared.sh"
rel=data/kitti_odom_eval/dataset/kitti_odom/gt_poses/07.txt
needs_shared "$shared" "$rel"
gt="$shared/$rel"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
run() {  # name flags...
  local name=$1; shift
  "$ffvo" simulate --gt "$gt" --out "$tmp/$name" --run --json "$tmp/$name.json" "$@" > "$tmp/$name.log" 2> "$tmp/$name.err" \
    || fail "$name: simulate failed: $(cat "$tmp/$name.err")"
  grep -q '"ate_loops_m"' "$tmp/$name.json" || fail "$name: no ATE in the evaluation"
  grep -q '"bad_chunks"' "$tmp/$name/postopt/report.json" || fail "$name: report.json lacks bad_chunks"
}
run walk --log-scale-walk 0.002
run drift --rot-drift 0.005
run scale --bad-scale-chunk 8
grep -q 'bad chunk 8: alignment to chunk 7' "$tmp/scale.err" || fail "2x-scale chunk 8 not reported: $(cat "$tmp/scale.err")"
grep -q '"chunk": 8' "$tmp/scale/postopt/report.json" || fail "2x-scale chunk 8 not in report.json"
run drop --drop-overlap-chunk 8
grep -q 'bad chunk 8: overlap with chunk 7 has' "$tmp/drop.err" || fail "chunk 8's missing overlap frames not reported"
# Bad settings: a clear error, not a crash.
set +e
"$ffvo" simulate --gt "$gt" --out "$tmp/bad" --run --bad-scale-chunk 999 > /dev/null 2> "$tmp/bad.err"; rc=$?
set -e
[ $rc = 1 ] || fail "out-of-range --bad-scale-chunk: exit $rc"
grep -q "out of range" "$tmp/bad.err" || fail "unclear message: $(cat "$tmp/bad.err")"
echo "simulate_noise: ok"
