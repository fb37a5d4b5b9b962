#!/usr/bin/env bash
# `ffvo run` end to end on a small synthetic sequence with the tiny random-weight golden model
# (int8): every output is written, an interrupted run (SIGKILL) resumes without recomputing its
# committed chunks and gives bitwise the same poses, and bad input fails with a clear message
# and leaves no partial file behind.
set -euo pipefail
ffvo=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$ffvo" synth --out "$tmp/seq" --seed 3 --split test --frames 36 --width 224 --height 70 --supersample 1 > /dev/null
"$ffvo" convert "$src/tests/data/golden/tiny_ffvo.safetensors" --out "$tmp/tiny.ffvo" --precision int8 > /dev/null

args=(--model "$tmp/tiny.ffvo" --width 224 --chunk 12 --overlap 6 --threads 2 --quiet)
"$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/a" --gt "$tmp/seq/poses.txt" --conf 0 --no-edge-filter
for f in poses_kitti.txt poses_tum.txt metrics.json manifest.json postopt.json map.ply map_topdown.png; do
  [ -s "$tmp/a/$f" ] || fail "missing output $f"
done
[ "$(wc -l < "$tmp/a/poses_kitti.txt")" = 36 ] || fail "poses_kitti.txt should have 36 lines"
grep -q '"ate_sim3_m"' "$tmp/a/metrics.json" || fail "metrics.json has no ATE"

# Interrupt: SIGKILL once two chunks are committed, then resume. On a longer sequence (96 frames:
# 15 chunks of 12) so that the kill lands mid-run, which is checked before resuming: fewer chunks
# committed than the run has, and no run manifest (written last). The uninterrupted reference run
# gives the chunk count and the poses the resumed run must reproduce.
"$ffvo" synth --out "$tmp/long" --seed 4 --split test --frames 96 --width 224 --height 70 --supersample 1 > /dev/null
"$ffvo" run "$tmp/long" "${args[@]}" --out "$tmp/ref" --no-map --no-loops
total=$(sed -n 's/^ *"chunks": \([0-9]*\).*/\1/p' "$tmp/ref/manifest.json")
[ "${total:-0}" -ge 10 ] || fail "reference run should have at least 10 chunks (got '$total')"
"$ffvo" run "$tmp/long" "${args[@]}" --out "$tmp/b" --no-map --no-loops &
pid=$!
for _ in $(seq 1 600); do
  n=$(grep -o '"kind": "chunk"' "$tmp/b/chunks/manifest.json" 2>/dev/null | wc -l || true)
  [ "${n:-0}" -ge 2 ] && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.05
done
kill -9 $pid 2>/dev/null || true
wait $pid 2>/dev/null || true
committed=$(grep -o '"kind": "chunk"' "$tmp/b/chunks/manifest.json" | wc -l)
[ "$committed" -ge 1 ] || fail "no chunk committed before the kill"
[ "$committed" -lt "$total" ] || fail "the kill landed after inference finished ($committed of $total chunks committed)"
[ ! -e "$tmp/b/manifest.json" ] || fail "the killed run finished (it wrote manifest.json) before the kill"
"$ffvo" run "$tmp/long" "${args[@]}" --out "$tmp/b" --no-map --no-loops --resume
resumed=$(sed -n 's/.*"resumed_chunks": \([0-9]*\).*/\1/p' "$tmp/b/manifest.json")
[ "${resumed:-x}" = "$committed" ] ||
  fail "the resumed run reused $resumed chunk(s), but $committed were committed before the kill"
[ "$(grep -o '"kind": "chunk"' "$tmp/b/chunks/manifest.json" | wc -l)" = "$total" ] ||
  fail "the resumed run did not commit all $total chunks"
cmp -s "$tmp/b/poses_kitti.txt" "$tmp/ref/poses_kitti.txt" || fail "resumed poses differ from an uninterrupted run"
echo "run_e2e: killed with $committed of $total chunks committed; the resume reused them all"
"$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/c" --no-map --no-loops
# Determinism across thread counts.
"$ffvo" run "$tmp/seq" --model "$tmp/tiny.ffvo" --width 224 --chunk 12 --overlap 6 --threads 1 --quiet \
  --out "$tmp/d" --no-map --no-loops
cmp -s "$tmp/c/poses_kitti.txt" "$tmp/d/poses_kitti.txt" || fail "poses differ between 1 and 2 threads"

# Bad input: a clear message naming the file, the right exit code, nothing partial left.
expect_fail() {  # code pattern command...
  local code=$1 pat=$2; shift 2
  set +e; out=$("$@" 2>&1); rc=$?; set -e
  [ $rc = "$code" ] || fail "expected exit $code, got $rc: $*: $out"
  echo "$out" | grep -q -- "$pat" || fail "message lacks '$pat': $out"
}
mkdir "$tmp/empty"
expect_fail 1 "$tmp/empty" "$ffvo" run "$tmp/empty" "${args[@]}" --out "$tmp/e"
expect_fail 2 "unknown option --frobnicate" "$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/e" --frobnicate
head -c 1000 "$tmp/tiny.ffvo" > "$tmp/trunc.ffvo"
expect_fail 1 "trunc.ffvo" "$ffvo" run "$tmp/seq" --model "$tmp/trunc.ffvo" --width 224 --out "$tmp/e"
printf 'not a png' > "$tmp/seq/image_2/000005.png"
expect_fail 1 "000005.png" "$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/f"
printf '1 2 3\n' > "$tmp/badgt.txt"
expect_fail 1 "badgt.txt" "$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/g" --gt "$tmp/badgt.txt"
if find "$tmp" -name '*.tmp.*' | grep -q .; then fail "partial files left: $(find "$tmp" -name '*.tmp.*')"; fi
echo "run_e2e: all checks passed"
