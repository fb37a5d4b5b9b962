#!/usr/bin/env bash
# Installs the built project into a temporary prefix and builds + runs a consumer project
# against it with find_package(ffvo).
set -euo pipefail
ffvo_bin=$1
build_dir=$(cd "$(dirname "$ffvo_bin")/.." && pwd)  # <build>/tools/ffvo
src_dir=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build_dir" --prefix "$tmp/prefix" > "$tmp/install.log"
test -x "$tmp/prefix/bin/ffvo"
test -f "$tmp/prefix/include/ffvo/runtime/cpu.h"
cmake -S "$src_dir/tests/install_consumer" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/cfg.log"
cmake --build "$tmp/build" -j2 > "$tmp/build.log"
"$tmp/build/consumer"
"$tmp/prefix/bin/ffvo" --version
# The pipeline program of docs/pipeline_api.md (full build): the page shows that very file.
if [ -x "$tmp/build/pipeline_consumer" ]; then
  awk '/^```cpp pipeline_consumer.cpp$/{on=1; next} /^```$/{on=0} on' "$src_dir/docs/pipeline_api.md" > "$tmp/doc.cpp"
  cmp -s "$tmp/doc.cpp" "$src_dir/tests/install_consumer/pipeline_consumer.cpp" ||
    { echo "FAIL: docs/pipeline_api.md's program differs from tests/install_consumer/pipeline_consumer.cpp" >&2; exit 1; }
  "$tmp/prefix/bin/ffvo" synth --out "$tmp/seq" --seed 3 --split test --frames 30 --width 448 --height 134 \
    --supersample 1 > /dev/null
  "$tmp/build/pipeline_consumer" "$tmp/seq" "$src_dir/models/ffvo_small_int8.ffvo" "$tmp/work" > "$tmp/out.txt"
  # The shipped model's 24 / 12: chunks 0..23 and 12..29, then a line per frame.
  grep -q "^chunk 0: frames 0..23" "$tmp/out.txt" || { echo "FAIL: no line for chunk 0" >&2; cat "$tmp/out.txt" >&2; exit 1; }
  grep -q "^chunk 1: frames 12..29" "$tmp/out.txt" || { echo "FAIL: no line for chunk 1" >&2; exit 1; }
  [ "$(grep -c '^frame ' "$tmp/out.txt")" = 30 ] || { echo "FAIL: not 30 poses" >&2; exit 1; }
  test -f "$tmp/work/manifest.json"
fi
