#!/usr/bin/env bash
# The rows of docs/perf_model.md's full-size table, one process per row (so each peak RSS is that
# row's), in the order given, appending the bench line and /usr/bin/time's peak RSS to LOG:
#   bench/full_size_rows.sh LOG BLOB:T [BLOB:T ...]
#   e.g. bench/full_size_rows.sh docs/data/perf_model_session4.txt int8:1 int8:8 int8:32 int8:120
# BLOB is int8, bf16 or f32: out/full_<BLOB>.ffvo (tools/reference/make_random_checkpoint.py and
# `ffvo convert --packed`, docs/perf_model.md). Uses build/bench/bench_model with 2 threads.
set -euo pipefail
log=$1
shift
bench=${FFVO_BENCH_MODEL:-build/bench/bench_model}
for row in "$@"; do
  blob=out/full_${row%%:*}.ffvo
  t=${row##*:}
  [[ -f $blob ]] || { echo "full_size_rows.sh: $blob: no such blob" >&2; exit 2; }
  tmp=$(mktemp)
  echo "# $(date -u +%FT%TZ) load $(cut -d' ' -f1-3 /proc/loadavg): $bench --blob $blob --frames $t --threads 2" >> "$log"
  /usr/bin/time -v "$bench" --blob "$blob" --frames "$t" --threads 2 > "$tmp" 2>&1 || { cat "$tmp" >&2; rm -f "$tmp"; exit 1; }
  grep -E "^(# blob|T=)" "$tmp" >> "$log"
  grep -E "Maximum resident|Elapsed" "$tmp" | sed 's/^\s*/#   time -v: /' >> "$log"
  rm -f "$tmp"
done
