#!/usr/bin/env bash
# `ffvo run` shows progress (frames/s and an ETA) on a terminal and nothing of it in a pipe or a
# file, so logs and CI output stay clean. The terminal is a pty from script(1) (util-linux).
set -euo pipefail
ffvo=$(readlink -f "$1")
src=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v script > /dev/null || fail "script(1) is missing (Debian package bsdutils / util-linux)"

"$ffvo" synth --out "$tmp/seq" --seed 3 --split test --frames 24 --width 224 --height 70 --supersample 1 > /dev/null
"$ffvo" convert "$src/tests/data/golden/tiny_ffvo.safetensors" --out "$tmp/tiny.ffvo" --precision int8 > /dev/null
args=(--model "$tmp/tiny.ffvo" --width 224 --chunk 12 --overlap 6 --threads 2 --no-map --no-loops)
progress_re='frames/s|ETA'

# stdout and stderr into one pipe.
"$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/pipe" 2>&1 | cat > "$tmp/pipe.log"
[ -s "$tmp/pipe/poses_kitti.txt" ] || fail "the piped run wrote no poses"
if grep -Eq "$progress_re" "$tmp/pipe.log"; then fail "progress in a pipe: $(grep -E "$progress_re" "$tmp/pipe.log" | head -3)"; fi
if grep -q $'\r' "$tmp/pipe.log"; then fail "carriage returns (a redrawn line) in a pipe"; fi
# stderr into a file, stdout into a pipe.
"$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/file" 2> "$tmp/file.err" | cat > /dev/null
if grep -Eq "$progress_re" "$tmp/file.err"; then fail "progress written into a file"; fi

# On a terminal: both stdout and stderr are the pty that script(1) gives the command.
cmd=$(printf '%q ' "$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/tty")
script -qec "$cmd" /dev/null < /dev/null > "$tmp/tty.log" 2>&1 || fail "the run on a pty failed: $(tail -5 "$tmp/tty.log")"
[ -s "$tmp/tty/poses_kitti.txt" ] || fail "the pty run wrote no poses"
grep -Eq '[0-9.]+ frames/s' "$tmp/tty.log" || fail "no frames/s on a terminal: $(head -c 600 "$tmp/tty.log")"
grep -Eq 'ETA [0-9]+:[0-9]+' "$tmp/tty.log" || fail "no ETA on a terminal: $(head -c 600 "$tmp/tty.log")"
# The count runs over the chunks' frames (overlaps included) and must reach its total.
grep -Eq ' ([0-9]+)/\1 ' "$tmp/tty.log" || fail "the progress line never reached its total: $(tr '\r' '\n' < "$tmp/tty.log" | tail -3)"
# --quiet silences it on a terminal too.
cmd=$(printf '%q ' "$ffvo" run "$tmp/seq" "${args[@]}" --out "$tmp/quiet" --quiet)
script -qec "$cmd" /dev/null < /dev/null > "$tmp/quiet.log" 2>&1 || fail "the --quiet run on a pty failed"
if grep -Eq "$progress_re" "$tmp/quiet.log"; then fail "progress on a terminal despite --quiet"; fi
echo "progress_quiet: all checks passed"
