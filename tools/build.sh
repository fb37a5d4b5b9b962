#!/usr/bin/env bash
# Configures and builds into ./build (Release, -j2 by default: these machines have 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B "${FFVO_BUILD_DIR:-build}" -DCMAKE_BUILD_TYPE=Release "$@" > /dev/null
cmake --build "${FFVO_BUILD_DIR:-build}" -j"${FFVO_JOBS:-2}"
