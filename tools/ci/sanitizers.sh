#!/usr/bin/env bash
# CI sanitizer pass (issue 7 §3):
#  (a) the whole ctest suite on an ASan + UBSan build (FFVO_SANITIZE=ON) in build-asan/;
#  (b) the runtime tests on a ThreadSanitizer build (FFVO_TSAN=ON, runtime-only) in build-tsan/,
#      which is where the thread pool and the multi-threaded kernels live.
# Both builds are Debug with -O1: asserts stay on (they catch bugs), and -O1 is the level the
# sanitizer docs recommend (-O0 makes the model tests several times slower for no extra findings).
# -g1 (line tables only) is all a sanitizer report needs for file:line stacks, and compiles and
# links faster than -g. Benchmarks are not built (the suite does not need them). The ASan run
# leaves out the tests labelled long_e2e (whole-drive evaluations whose commands the shorter
# cli_* tests also run under ASan; tests/CMakeLists.txt), 16 of its 38 summed test minutes in the last pre-check.
# Exits non-zero on any finding.
# Usage: bash tools/ci/sanitizers.sh [asan|tsan]   (default: both)
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
jobs="${FFVO_JOBS:-2}"
what="${1:-all}"
opt=(-DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" "-DCMAKE_C_FLAGS_DEBUG=-O1 -g1"
     -DFFVO_BUILD_BENCH=OFF)

# halt_on_error / abort: a report must fail the test that produced it, not scroll past.
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export LSAN_OPTIONS="suppressions=$root/tools/ci/lsan.supp:print_suppressions=0"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1"

if [ "$what" = all ] || [ "$what" = asan ]; then
  cmake -S . -B build-asan "${opt[@]}" -DFFVO_SANITIZE=ON > /dev/null
  cmake --build build-asan -j"$jobs"
  # The window-backend test needs an X server (as in tools/run_tests.sh).
  (cd build-asan &&
   xvfb-run -a -s "-screen 0 1024x768x24 -noreset" ctest --output-on-failure -j"$jobs" --timeout 1800 -LE long_e2e)
fi

if [ "$what" = all ] || [ "$what" = tsan ]; then
  cmake -S . -B build-tsan "${opt[@]}" -DFFVO_RUNTIME_ONLY=ON -DFFVO_TSAN=ON > /dev/null
  cmake --build build-tsan -j"$jobs" --target test_runtime test_quant
  # test_runtime holds the thread-pool tests and every threaded kernel (GEMM, attention, ops,
  # resize); test_quant the parallel blob verification. Run at the generic level and at the
  # best level this CPU has, so both kernel families go through TSan.
  for isa in generic ""; do
    echo "== TSan test_runtime FFVO_MAX_ISA=${isa:-<best>}"
    FFVO_MAX_ISA=$isa build-tsan/tests/test_runtime
  done
  echo "== TSan test_quant"
  build-tsan/tests/test_quant
  # ctest does not run in this build; the per-ISA symbol guard (issue 15 §0) does, here too.
  bash tests/lint/check_isa_symbols.sh build-tsan/runtime/libffvo_runtime.a
fi
echo "sanitizers: no findings"
