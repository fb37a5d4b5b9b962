#!/usr/bin/env bash
# Evaluate a stage-B training state as a candidate for the shipped model, with the product's own
# commands: export the checkpoint, convert it to f32 and int8 blobs carrying the shipped model's run
# defaults, then the speed diagnosis (docs/ablation.md), the synthetic ablation on held-out drives
# and the real KITTI 07 clip (issue 20). Works on a copy of the state, so it can run beside the
# training that is still writing it.
#
#   bash tools/train/eval_candidate.sh STATE.pt OUT_DIR [--quick]
#
# Needs out/synth_test (docs/synth.md) and ../shared/data/real; --quick runs only the speed diagnosis.
# Writes OUT_DIR/{ffvo_small.safetensors,f32.ffvo,int8.ffvo,chunk_scale.json,ablation.json,real.json}.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
state=${1:?usage: eval_candidate.sh STATE.pt OUT_DIR [--quick]}
out=${2:?usage: eval_candidate.sh STATE.pt OUT_DIR [--quick]}
quick=${3:-}
py=/usr/bin/python3
ffvo=$root/build/tools/ffvo
[ -f "$state" ] || { echo "eval_candidate: $state: no such state file" >&2; exit 1; }
[ -x "$ffvo" ] || { echo "eval_candidate: $ffvo: build the CLI first (tools/build.sh)" >&2; exit 1; }
[ -d "$root/out/synth_test" ] || { echo "eval_candidate: $root/out/synth_test: render the test split first (docs/synth.md)" >&2; exit 1; }
mkdir -p "$out/ckpt"
cp "$state" "$out/ckpt/stage_b_last.pt"
"$py" "$root/tools/train/train_stage_b.py" --export-only --backbone "$root/models/train_state/pi3_small.safetensors" \
  --random --ckpt-dir "$out/ckpt" > "$out/export.log"
mv "$out/ckpt/ffvo_small.safetensors" "$out/ffvo_small.safetensors"
defaults=(--native-width 224 --default-chunk 24 --default-overlap 12 --default-conf 0.03)
for p in f32 int8; do
  "$ffvo" convert "$out/ffvo_small.safetensors" --out "$out/$p.ffvo" --precision "$p" "${defaults[@]}" > /dev/null
done
"$py" "$root/tools/diagnose_chunk_scale.py" --data "$root/out/synth_test" --model "$out/f32.ffvo" \
  --out "$out/chunk_scale" --json "$out/chunk_scale.json" | tail -4
[ "$quick" = --quick ] && exit 0
"$py" "$root/tools/eval_ablation.py" --data "$root/out/synth_test" --f32 "$out/f32.ffvo" --int8 "$out/int8.ffvo" \
  --out "$out/ablation" --json "$out/ablation.json" | tail -12
"$py" "$root/tools/eval_real.py" --data "$root/../shared/data/real/kitti07_frames_0000_0159" \
  --f32 "$out/f32.ffvo" --int8 "$out/int8.ffvo" --out "$out/real" --json "$out/real.json" | tail -12
