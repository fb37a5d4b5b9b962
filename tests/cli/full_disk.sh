#!/usr/bin/env bash
# A full disk while `ffvo convert` and `ffvo run` write their outputs: the command must exit
# non-zero with a message naming the file it could not write, and leave no partial output
# behind - no "*.tmp.*" temporary and no truncated final file.
#
# Two ways to run out of space:
#  1. a file-size limit (ulimit -f) with SIGXFSZ ignored, so a write past the limit fails with
#     EFBIG ("File too large") - needs no privileges, always runs;
#  2. a small tmpfs (ENOSPC, "No space left on device") - needs root (mount); skipped, with a
#     message saying so, when mounting is not possible.
set -euo pipefail
ffvo=$(readlink -f "$1")
src=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
mnt="$tmp/small_fs"
cleanup() {
  mountpoint -q "$mnt" 2>/dev/null && umount "$mnt"
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$ffvo" synth --out "$tmp/seq" --seed 3 --split test --frames 24 --width 224 --height 70 --supersample 1 > /dev/null
"$ffvo" convert "$src/tests/data/golden/tiny_ffvo.safetensors" --out "$tmp/tiny.ffvo" --precision int8 > /dev/null
blob_kb=$(( $(stat -c %s "$tmp/tiny.ffvo") / 1024 ))
run_args=(--model "$tmp/tiny.ffvo" --width 224 --chunk 12 --overlap 6 --threads 2 --quiet
          --conf 0 --no-edge-filter --no-loops)
# A reference run without limits: the sizes of what `ffvo run` writes.
"$ffvo" run "$tmp/seq" "${run_args[@]}" --out "$tmp/ref" > /dev/null
chunk_kb=$(( $(stat -c %s "$tmp/ref/chunks/chunk_000000.ffc") / 1024 ))
map_kb=$(( $(stat -c %s "$tmp/ref/map.ply") / 1024 ))
[ "$map_kb" -gt $((chunk_kb + 64)) ] || fail "test premise: map.ply ($map_kb KiB) should be larger than a chunk ($chunk_kb KiB)"

# expect_full <dir> <file the message must name> <command...>: runs the command, checks the
# exit code, the message, that the named file does not exist and that no temporary is left.
expect_full() {
  local dir=$1 named=$2; shift 2
  set +e; out=$("$@" 2>&1); rc=$?; set -e
  [ $rc -ne 0 ] || fail "exit 0 although the disk was full: $*"
  [ $rc -lt 128 ] || fail "killed by signal $((rc - 128)) instead of an error: $*"
  echo "$out" | grep -q -- "$named" || fail "message does not name $named: $out"
  echo "$out" | grep -Eqi "space|too large|limit" || fail "message does not say why: $out"
  [ "$(echo "$out" | wc -l)" -le 5 ] || fail "more than 5 lines of messages: $(echo "$out" | head -20)"
  [ ! -e "$named" ] || fail "partial output left: $named ($(stat -c %s "$named") bytes)"
  if find "$dir" -name '*.tmp.*' | grep -q .; then fail "temporaries left: $(find "$dir" -name '*.tmp.*')"; fi
}

# 1. File-size limit. `trap '' XFSZ` makes the shell and the command it runs ignore SIGXFSZ.
limited() {  # limited <KiB> command...
  local kb=$1; shift
  (trap '' XFSZ; ulimit -f "$kb"; exec "$@")
}
mkdir "$tmp/o1"
expect_full "$tmp/o1" "$tmp/o1/tiny.ffvo" limited $((blob_kb / 2)) \
  "$ffvo" convert "$src/tests/data/golden/tiny_ffvo.safetensors" --out "$tmp/o1/tiny.ffvo" --precision int8
# A limit below one chunk: the chunk store's first chunk cannot be written.
expect_full "$tmp/o2" "$tmp/o2/chunks/chunk_000000.ffc" limited $((chunk_kb / 2)) \
  "$ffvo" run "$tmp/seq" "${run_args[@]}" --out "$tmp/o2"
# A limit between a chunk and the map: every chunk is written, the fused map is not.
expect_full "$tmp/o3" "$tmp/o3/map.ply" limited $(((chunk_kb + map_kb) / 2)) \
  "$ffvo" run "$tmp/seq" "${run_args[@]}" --out "$tmp/o3"
# Resuming with room again completes the run from the committed chunks.
"$ffvo" run "$tmp/seq" "${run_args[@]}" --out "$tmp/o3" --resume > /dev/null
cmp -s "$tmp/ref/poses_kitti.txt" "$tmp/o3/poses_kitti.txt" || fail "the resumed run's poses differ"
echo "full_disk: file-size limit checks passed"

# 2. A real full file system (tmpfs). Root only.
if [ "$(id -u)" != 0 ] || ! mkdir -p "$mnt" || ! mount -t tmpfs -o size=$((blob_kb / 2))k tmpfs "$mnt" 2>/dev/null; then
  echo "full_disk: SKIPPED the tmpfs checks (need root and mount; the file-size limit checks ran)"
  exit 0
fi
expect_full "$mnt" "$mnt/tiny.ffvo" \
  "$ffvo" convert "$src/tests/data/golden/tiny_ffvo.safetensors" --out "$mnt/tiny.ffvo" --precision int8
umount "$mnt"
# Room for the chunks and the small outputs but not for the map: fails at map.ply.
mount -t tmpfs -o size=$((4 * chunk_kb + map_kb / 2))k tmpfs "$mnt"
expect_full "$mnt" "$mnt/out/map.ply" "$ffvo" run "$tmp/seq" "${run_args[@]}" --out "$mnt/out"
umount "$mnt"
# Not even room for the first chunk.
mount -t tmpfs -o size=$((chunk_kb / 2))k tmpfs "$mnt"
expect_full "$mnt" "$mnt/out/chunks/chunk_000000.ffc" "$ffvo" run "$tmp/seq" "${run_args[@]}" --out "$mnt/out"
echo "full_disk: tmpfs (ENOSPC) checks passed"
