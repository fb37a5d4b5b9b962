#!/usr/bin/env bash
# Inspecting a finished run's aligned point maps (`ffvo render RUN_DIR --inspect`): a small
# synthetic drive run with the shipped model (4 chunks of 16 frames, overlap 8), rendered in each
# mode and checked through the picture summary the command prints (pixels of each chunk's
# palette colour, of the loop edges and of the selected frame's highlight), then bad run folders:
# a missing chunk file, a damaged chunk, no run_frames.json, --chunks outside the run - each one
# message naming the file or range, exit 1, no PNG written.
set -euo pipefail
ffvo=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$ffvo" synth --out "$tmp/seq" --seed 3 --split test --frames 40 --width 448 --height 134 --supersample 1 > /dev/null
"$ffvo" run "$tmp/seq" --model "$src/models/ffvo_small_int8.ffvo" --chunk 16 --overlap 8 --out "$tmp/run" \
  --threads 2 --quiet > /dev/null
run=$tmp/run

render() {  # render NAME args... -> $tmp/NAME.png, stdout in $tmp/NAME.out, stderr in $tmp/NAME.err
  local name=$1; shift
  "$ffvo" render "$run" --inspect --out "$tmp/$name.png" --width 640 --height 360 "$@" \
    > "$tmp/$name.out" 2> "$tmp/$name.err" || { cat "$tmp/$name.out" "$tmp/$name.err"; fail "render $name: $*"; }
  [ -s "$tmp/$name.png" ] || fail "render $name wrote no PNG"
}
px() {  # px NAME WHAT -> the pixel count the summary gives for WHAT ("chunk 2", "loop edges")
  sed -n "s/.*[:,] $2 \([0-9]*\) px.*/\1/p" "$tmp/$1.out"
}

# Colour by chunk (the default), all four chunks: each chunk's palette colour is on screen.
render all
for k in 0 1 2 3; do
  n=$(px all "chunk $k"); [ "${n:-0}" -gt 50 ] || { cat "$tmp/all.out"; fail "chunk $k colour: ${n:-none} px"; }
done
[ "$(px all "frame highlight")" -gt 20 ] || fail "no highlighted frustum / image border"
[ "$(px all "loop edges")" -eq 0 ] || fail "loop edges drawn though the run accepted none"

# One chunk: only its colour (the text lines use each shown chunk's colour too, so the others' are 0).
render one --chunks 1
[ "$(px one "chunk 1")" -gt 50 ] || fail "--chunks 1 does not show chunk 1"
for k in 0 2 3; do [ "$(px one "chunk $k")" -eq 0 ] || { cat "$tmp/one.out"; fail "--chunks 1 shows chunk $k"; }; done
render list --chunks 0,3
[ "$(px list "chunk 0")" -gt 50 ] && [ "$(px list "chunk 3")" -gt 50 ] || fail "--chunks 0,3"
[ "$(px list "chunk 1")" -eq 0 ] && [ "$(px list "chunk 2")" -eq 0 ] || fail "--chunks 0,3 shows 1 or 2"

# The worst pair: named on stderr and shown alone, two chunks.
render worst --worst
grep -q "^worst alignment: chunks [0-9]-[0-9] (rel_rmse" "$tmp/worst.err" || { cat "$tmp/worst.err"; fail "--worst names no pair"; }
pair=$(sed -n 's/^worst alignment: chunks \([0-9]\)-\([0-9]\).*/\1 \2/p' "$tmp/worst.err")
read -r a b <<<"$pair"
[ $((b - a)) -eq 1 ] || fail "worst pair $a-$b is not consecutive"
for k in 0 1 2 3; do
  n=$(px worst "chunk $k")
  if [ "$k" = "$a" ] || [ "$k" = "$b" ]; then [ "$n" -gt 50 ] || fail "--worst: chunk $k missing"
  else [ "$n" -eq 0 ] || fail "--worst: chunk $k shown"; fi
done

# The other colour modes and views render, and differ from colour by chunk.
for mode in frame confidence height rgb; do
  render "$mode" --color "$mode" --chunks 1:2
  [ "$(px "$mode" "chunk 1")" -lt "$(px all "chunk 1")" ] || fail "--color $mode still paints chunk colours"
done
render frames --inspect-frames 10:12 --frame 11
render orbit --view orbit --chunks 2
render chase --view chase --frame 20
cmp -s "$tmp/frame.png" "$tmp/height.png" && fail "colour by frame and by height give the same picture"

# Loop edges: a postopt.json with one accepted loop between chunks 0 and 3.
/usr/bin/python3 - "$run/postopt.json" <<'PY'
import json, sys
p = sys.argv[1]
j = json.load(open(p))
j["loops"] = [{"later": 35, "earlier": 3, "similarity": 0.9, "chunk_a": 3, "chunk_b": 0, "injected": False,
               "verdict": "accepted", "correction_rel": 0.01}]
j["loops_accepted"] = 1
json.dump(j, open(p, "w"))
PY
render loop
[ "$(px loop "loop edges")" -gt 10 ] || { cat "$tmp/loop.out"; fail "accepted loop not drawn"; }

# The window on the run (under Xvfb): keys ] (next chunk alone) and W (worst pair) through the
# run's key handler, checked in the screenshot's summary.
# Under ASan the window runs without LeakSanitizer, as viewer_window and cli_render_view_window
# do (tests/CMakeLists.txt): the GL driver GLFW loads under Xvfb leaks a few allocations in
# <unknown module> frames that no suppression can name (docs/hardening.md).
window_asan="${ASAN_OPTIONS:-}${ASAN_OPTIONS:+:}detect_leaks=0"
if [ -n "${DISPLAY:-}" ]; then
  view() {  # view NAME KEYS
    ASAN_OPTIONS="$window_asan" "$ffvo" view "$run" --frames 2 --width 640 --height 360 --keys "$2" --screenshot-at-exit "$tmp/$1.png" \
      > "$tmp/$1.out" 2> "$tmp/$1.err" || { cat "$tmp/$1.out" "$tmp/$1.err"; fail "view --keys $2"; }
  }
  view v_next "]]"   # the first ] shows chunk 0 alone, the second chunk 1
  [ "$(px v_next "chunk 1")" -gt 50 ] && [ "$(px v_next "chunk 0")" -eq 0 ] || { cat "$tmp/v_next.out"; fail "view ]]: not chunk 1 alone"; }
  view v_worst "W"
  grep -q "^worst alignment: chunks $a-$b " "$tmp/v_worst.err" || { cat "$tmp/v_worst.err"; fail "view W: not the pair $a-$b"; }
  [ "$(px v_worst "chunk $a")" -gt 50 ] && [ "$(px v_worst "chunk $b")" -gt 50 ] || fail "view W: the pair is not shown"
  view v_all "]A"    # one, then back to all
  [ "$(px v_all "chunk 3")" -gt 50 ] || fail "view ]A: not all chunks"
  # W without postopt.json: the message, and the window goes on showing what it showed.
  cp -r "$run" "$tmp/nopost"; rm "$tmp/nopost/postopt.json"
  ASAN_OPTIONS="$window_asan" "$ffvo" view "$tmp/nopost" --frames 2 --width 320 --height 180 --keys W --screenshot-at-exit "$tmp/np.png" \
    > "$tmp/np.out" 2> "$tmp/np.err" || { cat "$tmp/np.err"; fail "view --keys W without postopt.json exited"; }
  grep -q "postopt.json: missing: --worst needs" "$tmp/np.err" || { cat "$tmp/np.err"; fail "view W: no message"; }
  [ "$(px np "chunk 0")" -gt 20 ] || fail "view W without postopt.json: the picture changed"
else
  echo "no DISPLAY: the window part is skipped (run under xvfb-run -a)"
fi

# Bad run folders: one message naming the file, exit 1, no PNG.
expect_error() {  # expect_error FOLDER "message fragment" args...
  local dir=$1 want=$2; shift 2
  local rc=0
  "$ffvo" render "$dir" --inspect --out "$tmp/bad.png" "$@" > "$tmp/bad.out" 2>&1 || rc=$?
  [ $rc -eq 1 ] || { cat "$tmp/bad.out"; fail "exit $rc (want 1) for $dir $*"; }
  grep -qF -- "$want" "$tmp/bad.out" || { cat "$tmp/bad.out"; fail "message lacks '$want' for $dir $*"; }
  [ ! -e "$tmp/bad.png" ] || fail "a PNG was written for $dir $*"
}
expect_error "$run" "is outside the run, which has 0..3" --chunks 2:9
expect_error "$run" "--inspect-frames" --inspect-frames 50
cp -r "$run" "$tmp/nochunk"; rm "$tmp/nochunk/chunks/chunk_000002.ffc"
expect_error "$tmp/nochunk" "chunk_000002.ffc: listed in manifest.json but missing"
cp -r "$run" "$tmp/damaged"
size=$(stat -c %s "$tmp/damaged/chunks/chunk_000001.ffc")
printf '\x55\xaa\x55\xaa\x55\xaa\x55\xaa' | dd of="$tmp/damaged/chunks/chunk_000001.ffc" bs=1 seek=$((size / 2)) conv=notrunc 2> /dev/null
expect_error "$tmp/damaged" "chunk_000001.ffc"
cp -r "$run" "$tmp/noframes"; rm "$tmp/noframes/run_frames.json"
expect_error "$tmp/noframes" "run_frames.json: cannot open"
expect_error "$tmp/does_not_exist" "does_not_exist: no such run folder"
cp -r "$run" "$tmp/nopost2"; rm "$tmp/nopost2/postopt.json"
expect_error "$tmp/nopost2" "postopt.json: missing: --worst needs the run's alignments" --worst
echo "render inspect: all modes and bad input OK"
