#!/usr/bin/env bash
# The README's main-job command: install dependencies, build, render a held-out synthetic
# driving sequence, run the shipped int8 model on it in long mode (chunks + Sim(3)
# post-optimization + loop closure), fuse the map, and write poses, metrics and a top-down PNG
# of the map with the estimated and ground-truth trajectories into out/demo/run/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install_deps.sh
FFVO_BUILD_TARGET=ffvo bash tools/build.sh
ffvo=./build/tools/ffvo
out="${FFVO_DEMO_OUT:-out/demo}"
mkdir -p "$out"
start=$(date +%s)

model=models/ffvo_small_int8.ffvo
# The shipped small model's confidence head is under-confident (models/README.md): at pi3's
# default threshold of 0.1 it keeps ~1 k map points of a 240-frame drive, at 0.03 ~135 k.
extra=(--conf 0.03)
if [ ! -f "$model" ]; then
  # No trained model has landed yet: run the whole pipeline on the tiny random-weight test
  # model instead, and say so. Its poses and map are meaningless; the pipeline is real.
  echo "run_demo: NOTE: $model is not shipped yet; using the RANDOM-WEIGHT tiny test model."
  echo "run_demo: NOTE: the poses, metrics and map below are therefore meaningless."
  model="$out/tiny_random_int8.ffvo"
  "$ffvo" convert tests/data/golden/tiny_ffvo.safetensors --out "$model" --precision int8
  extra=(--conf 0 --no-edge-filter)
fi

seq="$out/seq_test_7"
[ -d "$seq" ] || "$ffvo" synth --out "$seq" --seed 7 --split test --frames 240 --width 224 --height 70
"$ffvo" run "$seq" --model "$model" --out "$out/run" --width 224 --chunk 24 --overlap 12 \
  --gt "$seq/poses.txt" "${extra[@]}"
echo "run_demo: $(( $(date +%s) - start )) s after the build"
echo "run_demo: poses   $out/run/poses_kitti.txt (and poses_tum.txt)"
echo "run_demo: metrics $out/run/metrics.json"
echo "run_demo: map     $out/run/map.ply, rendered to $out/run/map_topdown.png"
