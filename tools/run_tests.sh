#!/usr/bin/env bash
# The README's test command: install dependencies, build, run the whole suite. The window
# backend's test needs an X server, so the suite runs under xvfb-run; -noreset because Xvfb
# otherwise resets when its last client leaves, and a test that opens the display during that
# reset fails with "Failed to open display" (it did in CI). Then the vehicle build
# (runtime + quant + model only, -DFFVO_RUNTIME_ONLY=ON) is built and tested on its own, to prove
# it needs no OpenCV, Open3D, Ceres or GL.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install_deps.sh
bash tools/build.sh
(cd "${FFVO_BUILD_DIR:-build}" &&
 xvfb-run -a -s "-screen 0 1024x768x24 -noreset" ctest --output-on-failure -j2 --timeout 900)
FFVO_BUILD_DIR="${FFVO_BUILD_DIR:-build}-runtime-only" bash tools/build.sh -DFFVO_RUNTIME_ONLY=ON
(cd "${FFVO_BUILD_DIR:-build}-runtime-only" && ctest --output-on-failure -j2 --timeout 900)
