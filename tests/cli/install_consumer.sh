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
