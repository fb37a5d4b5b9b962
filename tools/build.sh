#!/usr/bin/env bash
# Configures and builds into ./build (Release, -j2 by default: these machines have 2 cores).
# FFVO_BUILD_TARGET=ffvo builds only the CLI; extra arguments go to the configure step. The full
# build includes the Python package's module (<build>/python; docs/python.md).
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${FFVO_BUILD_DIR:-build}"
python=(-DFFVO_BUILD_PYTHON=ON)
case " $* " in *FFVO_RUNTIME_ONLY=ON*) python=() ;; esac
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release "${python[@]}" "$@" > /dev/null
if [ -n "${FFVO_BUILD_TARGET:-}" ]; then
  cmake --build "$dir" -j"${FFVO_JOBS:-2}" --target "$FFVO_BUILD_TARGET"
else
  cmake --build "$dir" -j"${FFVO_JOBS:-2}"
fi
