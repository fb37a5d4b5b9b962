#!/usr/bin/env bash
# Loop closure on a short rendered revisit drive (issue 16 §1): tools/eval_loops.sh renders a
# `return` drive (down a street and back along it), runs the shipped int8 model with its
# model-card flags, and scores the loop candidates against the renderer's revisits.txt. Checks
# that the evaluation completes, writes its table, and accepts no false loop.
set -euo pipefail
ffvo=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
model="$src/models/ffvo_small_int8.ffvo"
if [ ! -f "$model" ]; then echo "SKIPPED: needs the shipped model $model"; exit 77; fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
FFVO=$ffvo MODEL=$model ROUTES=return SEEDS=3 FRAMES=320 bash "$src/tools/eval_loops.sh" "$tmp/eval" > "$tmp/log" 2>&1 \
  || fail "eval_loops.sh failed: $(tail -20 "$tmp/log")"
[ -s "$tmp/eval/return_3/seq/revisits.txt" ] || fail "no revisits.txt"
grep -q '^# i j seen_by_i seen_by_j' "$tmp/eval/return_3/seq/revisits.txt" || fail "revisits.txt has no column header"
grep -q '^| return (seeds 3) |' "$tmp/eval/loops_table.md" || fail "table lacks the route row: $(cat "$tmp/eval/loops_table.md")"
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3
false_loops=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["total"]["accepted_false"])' "$tmp/eval/loops.json")
[ "$false_loops" = 0 ] || fail "$false_loops false loop(s) accepted: $(cat "$tmp/eval/loops_table.md")"
grep -q '"bad_chunks"' "$tmp/eval/return_3/run/postopt.json" || fail "postopt.json lacks bad_chunks"
cat "$tmp/eval/loops_table.md"
echo "loops_rendered: ok"
