#!/usr/bin/env bash
# Loop closure measured end to end on rendered drives with real revisits (issue 16 §1):
# renders held-out (test-split) drives of the revisit routes with `ffvo synth`, runs the shipped
# int8 model on each with its model-card flags (`ffvo run --width 224 --chunk 24 --overlap 12
# --conf 0.03`, the network's own features and re-runs), re-runs the back end from the chunk
# folder for the ATE with and without loops, and scores every loop candidate of report.json
# against the renderer's revisits.txt (tools/eval_loops.py). docs/long_horizon.md quotes the table.
#
# usage: tools/eval_loops.sh [OUT_DIR]     (default out/eval_loops)
#   env: FFVO (binary, default build/tools/ffvo), MODEL (default models/ffvo_small_int8.ffvo),
#        ROUTES ("figure8 blocks return repeated palette"), SEEDS ("1 2"), SPLIT (test),
#        FRAMES (600), THREADS (2), EXTRA (more `ffvo run` flags, e.g. --loop-min-sim 0.9)
# Writes OUT_DIR/loops_table.md, OUT_DIR/loops.json and per drive OUT_DIR/<route>_<seed>/{seq,run}.
# Existing drives are reused (delete OUT_DIR to start over).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-out/eval_loops}
ffvo=${FFVO:-$root/build/tools/ffvo}
model=${MODEL:-$root/models/ffvo_small_int8.ffvo}
routes=${ROUTES:-figure8 blocks return repeated palette}
seeds=${SEEDS:-1 2}
split=${SPLIT:-test}
frames=${FRAMES:-600}
threads=${THREADS:-2}
read -r -a extra <<< "${EXTRA:-}"
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3
[ -x "$ffvo" ] || { echo "eval_loops: error: $ffvo: no ffvo binary (build it, or set FFVO)" >&2; exit 1; }
[ -f "$model" ] || { echo "eval_loops: error: $model: no such model" >&2; exit 1; }
mkdir -p "$out"
drives=()
start=$(date +%s)
for route in $routes; do
  for seed in $seeds; do
    d="$out/${route}_$seed"
    [ -f "$d/seq/synth.txt" ] || "$ffvo" synth --out "$d/seq" --seed "$seed" --split "$split" --route "$route" \
      --frames "$frames" --width 224 --height 70 --overwrite > /dev/null
    if [ ! -f "$d/run/ate.json" ]; then
      "$ffvo" run "$d/seq" --model "$model" --out "$d/run" --width 224 --chunk 24 --overlap 12 --conf 0.03 \
        --gt "$d/seq/poses.txt" --intrinsics "$d/seq/calib.txt" --threads "$threads" --no-map --quiet --resume \
        ${extra[@]+"${extra[@]}"}
      # The back end again from the chunk folder (stored loop chunks, no network): ATE with and without loops.
      "$ffvo" postopt "$d/run/chunks" --gt "$d/seq/poses.txt" --out "$d/run/postopt" --quiet \
        ${extra[@]+"${extra[@]}"} > "$d/run/postopt.log"
      cp "$d/run/postopt/ate.json" "$d/run/ate.json"
    fi
    drives+=("$route:$seed:$d/seq:$d/run")
    echo "eval_loops: $route seed $seed done ($(( $(date +%s) - start )) s)" >&2
  done
done
"$py" "$root/tools/eval_loops.py" --out "$out/loops_table.md" --json "$out/loops.json" "${drives[@]}"
echo "eval_loops: $(( $(date +%s) - start )) s; table in $out/loops_table.md" >&2
