#!/bin/bash
# ffvo render / view --lod (issue 19 §1): a LOD built by `ffvo map lod` from a synthetic street,
# rendered top, chase and orbit under a point budget (the printed drawn counts stay within it and
# fall with the budget), from a run folder holding lod/, as a video, in the window (when there is
# a display), and the errors: colour by frame, --lod with --cloud, a damaged points.bin (one
# message naming the file, exit 1, no picture).
set -euo pipefail
FFVO="$1"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
# 80 KITTI poses along +z a unit apart (camera axes = world axes), a street of 200k points.
for i in $(seq 0 79); do echo "1 0 0 0 0 1 0 0 0 0 1 $i"; done > "$TMP/traj.txt"
"$FFVO" render --traj "$TMP/traj.txt" --synth-points 200000 --save-cloud "$TMP/street.ply" --out "$TMP/full.png" \
  --width 640 --height 360 > "$TMP/log" 2>&1 || { cat "$TMP/log"; exit 1; }
"$FFVO" map lod "$TMP/street.ply" --out "$TMP/lod" --grid 64 --leaf-points 5000 > "$TMP/log" 2>&1 \
  || { cat "$TMP/log"; exit 1; }

# drawn LOG: the N of "wrote ... (N of M points drawn"; checks M is the whole tree.
drawn() {
  local line
  line=$(grep -o '[0-9]* of [0-9]* points drawn' "$1") || { echo "FAIL: no drawn count in $1" >&2; cat "$1" >&2; exit 1; }
  [ "${line#* of }" = "200000 points drawn" ] || { echo "FAIL: '$line': the total is not the tree's 200000" >&2; exit 1; }
  echo "${line%% of *}"
}
render() {  # render NAME ARGS...: renders $TMP/NAME.png, log in $TMP/NAME.log
  local name=$1
  shift
  "$FFVO" render --lod "$TMP/lod" --traj "$TMP/traj.txt" --width 640 --height 360 --out "$TMP/$name.png" "$@" \
    > "$TMP/$name.log" 2>&1 || { cat "$TMP/$name.log"; echo "FAIL: render $name"; exit 1; }
  test -s "$TMP/$name.png"
}
for view in top chase orbit; do
  render "$view" --view "$view" --frame 20 --max-points 30000 --bench
  n=$(drawn "$TMP/$view.log")
  cat "$TMP/$view.log"
  [ "$n" -le 30000 ] || { echo "FAIL: $view drew $n points over the 30000 budget"; exit 1; }
  [ "$n" -ge 3000 ] || { echo "FAIL: $view drew only $n points"; exit 1; }
  grep -q "level of detail: [0-9]* of [0-9]* nodes drawn" "$TMP/$view.log" || { echo "FAIL: $view: no node line"; exit 1; }
  grep -q "bench: .*peak RSS [0-9]* MiB, nodes loaded [0-9]" "$TMP/$view.log" || { echo "FAIL: $view: no bench line"; exit 1; }
  # A smaller budget draws fewer points.
  render "${view}_small" --view "$view" --frame 20 --max-points 8000
  small=$(drawn "$TMP/${view}_small.log")
  [ "$small" -le 8000 ] && [ "$small" -lt "$n" ] || { echo "FAIL: $view: budget 8000 drew $small (30000: $n)"; exit 1; }
done
# The default budget (5 M) covers this tree: the top view at a fine point size reads every level.
render default --point-size 1
[ "$(drawn "$TMP/default.log")" -gt 100000 ] || { echo "FAIL: the default budget drew too little"; exit 1; }

# A finer screen-space error draws more points under the same budget.
render fine --point-size 1 --lod-error 0.25 --max-points 150000
[ "$(drawn "$TMP/fine.log")" -gt "$(drawn "$TMP/top.log")" ] || { echo "FAIL: --lod-error 0.25 drew no more"; exit 1; }

# A run folder holding lod/ (and a manifest saying metres): --lod RUN_DIR finds it.
mkdir "$TMP/run"
cp -r "$TMP/lod" "$TMP/run/lod"
echo '{"units": "metres"}' > "$TMP/run/manifest.json"
"$FFVO" render --lod "$TMP/run" --out "$TMP/run.png" --max-points 20000 > "$TMP/run.log" 2>&1 \
  || { cat "$TMP/run.log"; exit 1; }
grep -q "lengths in metres" "$TMP/run.log" || { cat "$TMP/run.log"; echo "FAIL: the run's manifest was not read"; exit 1; }

# A fly-through video from the LOD (OpenCV's writer).
"$FFVO" render --lod "$TMP/lod" --traj "$TMP/traj.txt" --video "$TMP/chase.avi" --size 320x180 --stride 10 \
  --max-points 20000 > "$TMP/video.log" 2>&1 || { cat "$TMP/video.log"; exit 1; }
grep -q "wrote $TMP/chase.avi (8 frames" "$TMP/video.log" || { cat "$TMP/video.log"; echo "FAIL: video"; exit 1; }

# Errors: one message, exit 1, no picture.
expect_error() {  # expect_error PATTERN ARGS...
  local pattern=$1
  shift
  rm -f "$TMP/bad.png"
  if "$FFVO" render --out "$TMP/bad.png" "$@" > "$TMP/bad.log" 2>&1; then
    echo "FAIL: '$*' succeeded"; exit 1
  fi
  grep -q "$pattern" "$TMP/bad.log" || { cat "$TMP/bad.log"; echo "FAIL: '$*' did not say '$pattern'"; exit 1; }
  [ ! -e "$TMP/bad.png" ] || { echo "FAIL: '$*' wrote a picture"; exit 1; }
}
expect_error "colour by frame needs the full cloud (--cloud), not --lod" --lod "$TMP/lod" --color frame
expect_error "use one of --cloud, --lod" --lod "$TMP/lod" --cloud "$TMP/street.ply"
expect_error "lod-error needs --lod" --cloud "$TMP/street.ply" --lod-error 1
expect_error "manifest.json: not a LOD folder" --lod "$TMP/run/manifest.json"
mkdir "$TMP/empty"
expect_error "$TMP/empty" --lod "$TMP/empty"
cp -r "$TMP/lod" "$TMP/damaged"
truncate -s 1000000 "$TMP/damaged/points.bin"
expect_error "points.bin" --lod "$TMP/damaged"
# A damaged node (zeros over the middle of points.bin): the checksum fails when it is read,
# at open (the top levels) or while drawing; the message names points.bin either way.
cp -r "$TMP/lod" "$TMP/zeroed"
dd if=/dev/zero of="$TMP/zeroed/points.bin" bs=16 seek=50000 count=100000 conv=notrunc status=none
expect_error "points.bin" --lod "$TMP/zeroed" --point-size 1

# The window runs without LeakSanitizer under ASan, as in the other window tests: Mesa's GLX under
# Xvfb leaks 240 bytes in <unknown module> frames no suppression can name (docs/hardening.md).
window_asan="${ASAN_OPTIONS:-}${ASAN_OPTIONS:+:}detect_leaks=0"
if [ -n "${DISPLAY:-}" ]; then
  ASAN_OPTIONS="$window_asan" "$FFVO" view --lod "$TMP/lod" --traj "$TMP/traj.txt" --width 320 --height 240 --bench --frames 8 --view orbit \
    > "$TMP/view.log" 2>&1 || { cat "$TMP/view.log"; exit 1; }
  cat "$TMP/view.log"
  pattern="bench: window 320x240, 8 frames, point size [0-9]*: picture complete after [0-9]* frames; "
  pattern+="still median .* ms, p90 .*; moving median .*nodes: [0-9]* drawn"
  grep -q "$pattern" "$TMP/view.log" || { echo "FAIL: no window bench line"; exit 1; }
  if ASAN_OPTIONS="$window_asan" "$FFVO" view --lod "$TMP/zeroed" --width 320 --height 240 --frames 8 --point-size 1 > "$TMP/view_bad.log" 2>&1; then
    echo "FAIL: the window drew a damaged LOD"; exit 1
  fi
  grep -q "points.bin" "$TMP/view_bad.log" || { cat "$TMP/view_bad.log"; echo "FAIL: the window's error"; exit 1; }
else
  echo "SKIP (window part): DISPLAY is not set"
fi
echo ok
