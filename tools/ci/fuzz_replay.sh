#!/usr/bin/env bash
# CI for the fuzz targets (issue 16 §2): builds every libFuzzer target in fuzz/ with clang
# (ASan + UBSan + libFuzzer, a runtime-only configure that finds Eigen, Open3D and OpenCV itself)
# and replays each target's committed corpus, fuzz/corpus_<name> for fuzz_<name>: every file
# runs once through the harness, no fuzzing, so this takes seconds once built. A crash, a
# sanitizer report, a harness invariant (abort), a timeout or a blown memory limit fails it.
# Long fuzzing runs are a manual step: docs/hardening.md.
# Env: FFVO_FUZZ_BUILD_DIR (default build-fuzz), FFVO_JOBS (default 2).
set -euo pipefail
cd "$(dirname "$0")/../.."
dir="${FFVO_FUZZ_BUILD_DIR:-build-fuzz}"

# clang's libFuzzer and sanitizer runtimes are in libclang-rt-14-dev, only a recommendation of
# clang (so named here for --no-install-recommends); the rest is what the targets compile against.
pkgs=(cmake make g++ clang libclang-rt-14-dev libpng-dev libjpeg-dev libeigen3-dev libopen3d-dev
      libopencv-dev)
source tools/ci/apt_ensure.sh
apt_ensure fuzz_replay "${pkgs[@]}"

CC=clang CXX=clang++ cmake -S . -B "$dir" -DFFVO_RUNTIME_ONLY=ON -DFFVO_BUILD_FUZZ=ON \
  -DFFVO_BUILD_TESTS=OFF > /dev/null
cmake --build "$dir" -j"${FFVO_JOBS:-2}" --target fuzz_all

export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1"
# The one known third-party leak (Open3D's PLY reader on a rejected file) is suppressed by name.
export LSAN_OPTIONS="suppressions=$PWD/tools/ci/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
n_targets=0
for corpus in fuzz/corpus_*; do
  name=${corpus#fuzz/corpus_}
  bin="$dir/fuzz/fuzz_$name"
  [ -x "$bin" ] || { echo "fuzz_replay: $corpus has no target $bin" >&2; exit 1; }
  files=("$corpus"/*)
  [ -e "${files[0]}" ] || { echo "fuzz_replay: $corpus is empty" >&2; exit 1; }
  start=$(date +%s%N)
  # Files as arguments: libFuzzer runs each once and exits (a folder would start fuzzing).
  if ! "$bin" -rss_limit_mb=2560 -timeout=60 "${files[@]}" > "$dir/replay_$name.log" 2>&1; then
    tail -40 "$dir/replay_$name.log" >&2
    echo "fuzz_replay: FAIL fuzz_$name (log: $dir/replay_$name.log)" >&2
    exit 1
  fi
  ms=$(( ($(date +%s%N) - start) / 1000000 ))
  printf 'fuzz_replay: fuzz_%-16s %4d inputs  %d.%03d s\n' "$name" "${#files[@]}" $((ms / 1000)) $((ms % 1000))
  n_targets=$((n_targets + 1))
done
# Every target has a corpus (a target added without one would otherwise never run here).
n_bins=$(find "$dir/fuzz" -maxdepth 1 -type f -name 'fuzz_*' -perm -u+x | wc -l)
[ "$n_bins" = "$n_targets" ] || { echo "fuzz_replay: $n_bins targets but $n_targets corpora" >&2; exit 1; }
echo "fuzz_replay: $n_targets targets, every committed corpus replayed without a finding"
