#!/usr/bin/env bash
# `ffvo run --online`: the frames go through ffvo::Pipeline as a live feed (the frame count is
# not told to it). One JSON line per completed chunk (the shipped model's 24 / 12 on 40 frames:
# [0,24), [12,36), then the tail [24,40) from finish()), each with its poses, then a "finished"
# line; the final poses are bitwise those of the offline run; the options that cannot go with
# it are refused with the reason.
set -euo pipefail
ffvo=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
model="$src/models/ffvo_small_int8.ffvo"
"$ffvo" synth --out "$tmp/seq" --seed 3 --split test --frames 40 --width 448 --height 134 --supersample 1 > /dev/null
args=(--model "$model" --threads 2 --quiet --no-map)
"$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/off" > /dev/null
"$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/on" --online > "$tmp/lines.jsonl"
cmp "$tmp/off/poses_kitti.txt" "$tmp/on/poses_kitti.txt" || fail "online poses differ from the offline run's"
grep -q '"online": true' "$tmp/on/manifest.json" || fail "manifest does not say online"
python3 - "$tmp/lines.jsonl" <<'PY' || fail "JSON lines are not as expected"
import json, math, sys
lines = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
done = lines[-1]
chunks = [l for l in lines[:-1] if "chunk" in l]
passes = [l for l in lines[:-1] if l.get("loop_update")]
assert len(chunks) + len(passes) == len(lines) - 1, lines
# A mid-drive loop pass needs three chunks in, and the third here is the tail (finish() closes
# the loops itself): none (tests/pipeline covers the passes).
assert passes == [], passes
assert done.get("finished") is True and done["frames"] == 40 and done["chunks"] == 3, done
assert [(c["chunk"], c["begin"], c["end"]) for c in chunks] == [(0, 0, 24), (1, 12, 36), (2, 24, 40)], chunks
for c in chunks:
    assert len(c["poses"]) == c["end"] - c["begin"], c["chunk"]
    assert all(len(p) == 12 and all(math.isfinite(v) for v in p) for p in c["poses"]), c["chunk"]
    assert c["latency_s"] >= c["network_s"] > 0, c
    assert 0 <= c["final_frames"] <= c["begin"] + 1e9
assert chunks[0]["final_frames"] == 0 and chunks[1]["final_frames"] > 0, [c["final_frames"] for c in chunks]
PY
expect_fail() {  # text, then the command
  local text=$1
  shift
  if "$@" > "$tmp/out" 2> "$tmp/err"; then fail "accepted: $*"; fi
  grep -q -- "$text" "$tmp/err" || { cat "$tmp/err" >&2; fail "no '$text' in the error"; }
}
expect_fail "choose one" "$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/x" --online --json
expect_fail "cannot --resume" "$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/on" --online --resume
expect_fail "needs --online" "$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/x" --realtime 10
expect_fail "is not a rate" "$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/x" --online --realtime -1
expect_fail "is negative" "$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/x" --online --live-loops -2
echo "run_online: ok"
