#!/usr/bin/env bash
# CI for the aarch64 vehicle build: cross-compiles runtime + quant + model (-DFFVO_RUNTIME_ONLY=ON)
# with Debian's g++-aarch64-linux-gnu and runs their test suites under qemu-user.
#   - ctest runs test_runtime and test_model once per aarch64 level (FFVO_MAX_ISA=generic,
#     neon, neon_dot, neon_fp16) on qemu's default "max" CPU (NEON + dotprod + fp16), plus
#     test_quant once;
#   - then test_runtime again on an emulated Cortex-A53 (QEMU_CPU=cortex-a53: no dotprod, no
#     fp16), so the HWCAP detection itself, not only the FFVO_MAX_ISA cap, picks the plain NEON
#     kernels.
# Timings under qemu say nothing about performance (docs/aarch64.md).
# Env: FFVO_AARCH64_BUILD_DIR (default build-aarch64), FFVO_JOBS (default 2).
set -euo pipefail
cd "$(dirname "$0")/../.."
dir="${FFVO_AARCH64_BUILD_DIR:-build-aarch64}"

# Packages: the cross compiler, qemu-user, and the arm64 multiarch -dev packages the libraries
# and tests link (libpng, libjpeg, gtest). Multiarch needs the arm64 architecture enabled.
pkgs=(cmake make g++-aarch64-linux-gnu qemu-user
      libpng-dev:arm64 libjpeg62-turbo-dev:arm64 libgtest-dev:arm64)
source tools/ci/apt_ensure.sh
APT_ENSURE_ARCH=arm64 apt_ensure aarch64 "${pkgs[@]}"

cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/toolchains/aarch64-linux-gnu.cmake" \
  -DFFVO_RUNTIME_ONLY=ON -DFFVO_BUILD_BENCH=OFF > /dev/null
# The test binaries only: the ffvo CLI is not run under emulation here.
cmake --build "$dir" -j"${FFVO_JOBS:-2}" --target test_runtime test_quant test_model

cd "$dir"
ctest --output-on-failure -j"${FFVO_JOBS:-2}" --timeout 900
# On the A53 the dotprod / fp16 levels are above the CPU and report as skipped; the levels it
# has run (the detection of a smaller core).
QEMU_CPU=cortex-a53 ctest --output-on-failure -R '^runtime_isa_(generic|neon|neon_dot|neon_fp16)$' --timeout 900
