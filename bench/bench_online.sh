#!/usr/bin/env bash
# Latency and sustained throughput of the online pipeline (`ffvo run --online`, ffvo::Pipeline):
# per configuration, one run fed as fast as frames are read (sustained frames/s: the network's
# pace) and one paced at 80 % of that rate, as a live camera would feed it (latency: a chunk's
# last frame in -> its poses out). Prints markdown rows for docs/perf_online.md.
#
# usage: bench/bench_online.sh FFVO_BIN [FULL_SIZE_BLOB]
#   FULL_SIZE_BLOB: a full-size pi3 + FFVO blob (random weights: docs/perf_model.md shows how
#   to make one); run at 518x154, chunk 8 / overlap 4 (a 120-frame chunk takes minutes here).
# Threads: 2 (this project's machines). Run it on a quiet host; `chrt -f 10` steadies it.
set -euo pipefail
ffvo=$(readlink -f "$1")
full=${2:-}
src=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
summ() { python3 "$src/tools/summarize_online.py" "$@"; }
rate() { python3 -c "import json,sys; print(json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])['frames_per_s'])" "$1"; }

echo "CPU: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; $(date -u +%F)"
echo
echo "| configuration | frames | chunks | sustained frames/s | network s / chunk (median) | store + align s / chunk (median) | latency median s | latency max s |"
echo "|---|---|---|---|---|---|---|---|"

one() {  # label seq model extra-args...
  local label=$1 seq=$2 model=$3
  shift 3
  "$ffvo" run "$seq" --model "$model" --out "$tmp/run" --online --threads 2 --no-map --quiet "$@" > "$tmp/free.jsonl"
  summ "$tmp/free.jsonl" "$label, fed as fast as read"
  local r
  r=$(python3 -c "print(round(0.8 * float('$(rate "$tmp/free.jsonl")'), 3))")
  rm -rf "$tmp/run"
  "$ffvo" run "$seq" --model "$model" --out "$tmp/run" --online --threads 2 --no-map --quiet --realtime "$r" "$@" \
    > "$tmp/paced.jsonl"
  summ "$tmp/paced.jsonl" "$label, paced at $r frames/s"
  rm -rf "$tmp/run"
}

# The shipped model at its native 224 (chunk 24 / overlap 12 from its blob), 96 frames.
"$ffvo" synth --out "$tmp/small" --seed 5 --split test --frames 96 --width 448 --height 134 --supersample 1 > /dev/null
one "shipped int8 (ffvo_small_int8), 224x70, chunk 24/12" "$tmp/small" "$src/models/ffvo_small_int8.ffvo"

if [ -n "$full" ]; then
  "$ffvo" synth --out "$tmp/full" --seed 5 --split test --frames 16 --width 1036 --height 308 --supersample 1 > /dev/null
  one "full size int8 (random weights), 518x154, chunk 8/4" "$tmp/full" "$full" --width 518 --chunk 8 --overlap 4
fi
