#!/usr/bin/env bash
# ffvo compare against the committed float64 reference dump of the tiny model: the f32 blob
# passes at 1e-4 at every stage, the int8 blob fails that bound (the gate can fail), and a dump
# of another configuration is refused with a message naming the file and tensor.
set -euo pipefail
ffvo="$1"
src="$(cd "$(dirname "$0")/../.." && pwd)"
g="$src/tests/data/golden"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

"$ffvo" convert "$g/tiny_ffvo.safetensors" --out "$tmp/f32.ffvo" --precision f32 > /dev/null
"$ffvo" convert "$g/tiny_ffvo.safetensors" --out "$tmp/int8.ffvo" --precision int8 > /dev/null

"$ffvo" compare "$tmp/f32.ffvo" "$g/tiny_stages.safetensors" --frames "$g/tiny_frames.safetensors" \
  --stages --json "$tmp/f32.json" > "$tmp/f32.txt"
grep -q "0 above tol" "$tmp/f32.txt" || { cat "$tmp/f32.txt"; echo "FAIL: f32 blob off the reference"; exit 1; }
n=$(grep -c '"kind": "stage"' "$tmp/f32.json")
[ "$n" -ge 30 ] || { echo "FAIL: only $n stages compared"; exit 1; }

if "$ffvo" compare "$tmp/int8.ffvo" "$g/tiny_stages.safetensors" --frames "$g/tiny_frames.safetensors" \
     --quiet > "$tmp/int8.txt"; then
  echo "FAIL: the int8 blob passed a 1e-4 bound"; exit 1
fi
grep -q "FAIL" "$tmp/int8.txt"

# the window dump has no frames of this size: refused, naming the file
if "$ffvo" compare "$tmp/f32.ffvo" "$g/tiny_window_stages.safetensors" 2> "$tmp/err.txt"; then
  echo "FAIL: a dump without imgs was accepted"; exit 1
fi
grep -q "tiny_window_stages.safetensors" "$tmp/err.txt" || { cat "$tmp/err.txt"; exit 1; }
echo "compare_reference: ok ($n stages)"
