#!/usr/bin/env bash
# tools/eval_real.py on the first 48 real KITTI 07 frames (issue 20 §1): the shipped model (int8
# and f32, FFVO decoder and pi3's camera head, with the model's own defaults) and the three
# anchors (identity, oracle line, ORB VO) complete, and every ATE / RPE stays within
# max(0.2 m, 10 %) (RPE: max(0.05, 10 %)) of the documented figures, docs/data/real_kitti07_0000_0048.json
# (docs/ablation.md "Real frames").
set -euo pipefail
ffvo=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
. "$src/tests/common/needs_shared.sh"
needs_shared "$2" data/real/kitti07_frames_0000_0159/poses.txt
py=/usr/bin/python3
"$py" -c "import cv2, numpy" 2> /dev/null \
  || { echo "FAIL: $py has no cv2 / numpy (Debian python3-opencv; tools/install_deps.sh)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$py" "$src/tools/eval_real.py" --data "$2/data/real/kitti07_frames_0000_0159" --end 48 --ffvo "$ffvo" \
  --out "$tmp/run" --json "$tmp/w48.json" --check "$src/docs/data/real_kitti07_0000_0048.json" \
  --abs-tol 0.2 --rel-tol 0.10
grep -q '"run_flags": "the model' "$tmp/w48.json" || { echo "FAIL: the runs did not use the model's defaults" >&2; exit 1; }
grep -q '"network_input": "224x70"' "$tmp/w48.json" || { echo "FAIL: not the model's native width" >&2; exit 1; }
echo ok
