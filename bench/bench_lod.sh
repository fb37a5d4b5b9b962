#!/usr/bin/env bash
# Rendering a level-of-detail octree out of core (issue 19 §1): 3840x2160 top, chase and orbit
# renders under the default 5 M-point budget, each under /usr/bin/time -v (wall clock, peak
# RSS: the issue asks <= 10 s and <= 2 GiB at 200 M points), then the window's frame times at
# 1280x720 for budgets of 1, 5 and 10 M points under xvfb-run (llvmpipe, the software renderer
# CI has): median and p90 with the view still (once the picture is complete: the window loads
# at most 500k points a frame) and while it moves.
#
# usage: bench/bench_lod.sh FFVO_BIN LOD_DIR TRAJ [FRAMES]
#   LOD_DIR: `ffvo map lod` output (or bench_lod_build's); TRAJ: the drive's poses (KITTI),
#   for the chase view and the trajectory line. FRAMES: window frames per run (default 30).
# The chase view sits behind the middle pose. Prints one line per render and per budget.
set -euo pipefail
ffvo=$(readlink -f "$1")
lod=$2
traj=$3
frames=${4:-30}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
poses=$(grep -c . "$traj")
echo "CPU: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; $(date -u +%F); LOD $lod, $poses poses"

for view in top chase orbit; do
  /usr/bin/time -v "$ffvo" render --lod "$lod" --traj "$traj" --view "$view" --frame $((poses / 2)) \
    --width 3840 --height 2160 --out "$tmp/$view.png" --bench > "$tmp/$view.log" 2> "$tmp/$view.time" \
    || { cat "$tmp/$view.log" "$tmp/$view.time"; exit 1; }
  wall=$(sed -n 's/^.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$tmp/$view.time")
  rss=$(sed -n 's/^.*Maximum resident set size (kbytes): //p' "$tmp/$view.time")
  user=$(sed -n 's/^.*User time (seconds): //p' "$tmp/$view.time")
  sys=$(sed -n 's/^.*System time (seconds): //p' "$tmp/$view.time")
  echo "render $view 3840x2160: wall $wall, user $user s, sys $sys s, peak RSS $((rss / 1024)) MiB"
  sed -n 's/^wrote [^ ]* (\(.*\))$/  \1/p; s/^level of detail: /  /p; s/^bench: /  bench: /p' "$tmp/$view.log"
done

# window WHAT FRAMES ARGS...: one `ffvo view --bench` line.
window() {
  local what=$1 n=$2
  shift 2
  xvfb-run -a -s "-screen 0 1280x720x24 -noreset" /usr/bin/time -v "$ffvo" view --lod "$lod" --traj "$traj" \
    --width 1280 --height 720 --frames "$n" --frame $((poses / 2)) --bench "$@" \
    > "$tmp/view.log" 2> "$tmp/view.time" || { cat "$tmp/view.log" "$tmp/view.time"; exit 1; }
  local rss
  rss=$(sed -n 's/^.*Maximum resident set size (kbytes): //p' "$tmp/view.time")
  echo "window $what: $(sed -n 's/^bench: //p' "$tmp/view.log") (time -v: $((rss / 1024)) MiB)"
}
# The default budget (5 M) in each view, the screen-space error at the point size (what a user sees).
for view in top orbit chase; do
  window "$view view, budget 5000000" "$frames" --view "$view"
done
# Each budget in the chase view: at the default error (the budget binds only where the view asks
# for that many points), and bound by the budget (a fine error of 0.25 px at point size 1). The
# window reads 500k points a frame, so a full budget takes budget / 500k frames to load: the
# first half of the frames (the still ones) gets those on top.
for budget in 1000000 5000000 10000000; do
  window "chase view, budget $budget" "$frames" --view chase --max-points "$budget"
  window "chase view, budget $budget, --lod-error 0.25" $((frames + 2 * budget / 500000)) --view chase \
    --max-points "$budget" --point-size 1 --lod-error 0.25
done
