#!/bin/bash
# ffvo view (the GLFW window) for a few frames under Xvfb, with a screenshot at exit; skipped
# (exit 0 with a note) when there is no display.
set -eu
FFVO="$1"
DATA="$(cd "$(dirname "$0")/../data/viewer" && pwd)"
if [ -z "${DISPLAY:-}" ]; then echo "SKIP: DISPLAY is not set (run the suite under xvfb-run -a)"; exit 0; fi
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
"$FFVO" view --traj "$DATA/straight.kitti" --synth-points 20000 --frames 5 --play --width 320 --height 240 \
  --screenshot-dir "$TMP" --screenshot-at-exit "$TMP/last.png"
test -s "$TMP/last.png"
echo ok
