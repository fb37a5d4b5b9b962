#!/usr/bin/env bash
# ffvo synth end to end: a tiny sequence and a tiny batch, their files, and clear errors for bad
# sizes and unwritable folders. $1 = ffvo binary.
set -u
FFVO="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$FFVO" synth --out "$T/seq" --seed 2 --frames 3 --width 64 --height 32 --route loop > "$T/log" 2>&1 \
  || fail "synth failed: $(cat "$T/log")"
[ -d "$T/seq.partial" ] && fail "partial folder left behind"
for f in calib.txt poses.txt times.txt synth.txt image_2/000002.png depth/000002.png sky/000002.png; do
  [ -s "$T/seq/$f" ] || fail "missing $f"
done
[ "$(wc -l < "$T/seq/poses.txt")" -eq 3 ] || fail "poses.txt should have 3 lines"
grep -q '^P2: ' "$T/seq/calib.txt" || fail "calib.txt has no P2"
grep -q '^route = loop$' "$T/seq/synth.txt" || fail "route not recorded"
ls "$T/seq" | grep -q tmp && fail "temporary files left"

# Existing folder: refused, then replaced with --overwrite.
"$FFVO" synth --out "$T/seq" --seed 2 --frames 3 --width 64 --height 32 > "$T/log" 2>&1 && fail "overwrote without --overwrite"
grep -q "already exists" "$T/log" || fail "unclear message for an existing folder: $(cat "$T/log")"
"$FFVO" synth --out "$T/seq" --seed 2 --frames 2 --width 64 --height 32 --overwrite > "$T/log" 2>&1 \
  || fail "--overwrite failed: $(cat "$T/log")"
[ "$(wc -l < "$T/seq/poses.txt")" -eq 2 ] || fail "--overwrite did not replace the sequence"

# Batch of two.
"$FFVO" synth --batch 2 --out "$T/batch" --split test --frames 2 --width 48 --height 24 > "$T/log" 2>&1 \
  || fail "batch failed: $(cat "$T/log")"
[ -s "$T/batch/seq_001/image_2/000001.png" ] || fail "batch sequence missing"
[ "$(cat "$T/batch/sequences.txt")" = "$(printf 'seq_000\nseq_001')" ] || fail "sequences.txt wrong"

# Errors: bad size (exit 1, names the problem), bad split, unwritable folder.
"$FFVO" synth --out "$T/bad" --width 4 --height 32 > "$T/log" 2>&1; rc=$?
[ $rc -eq 1 ] || fail "bad size exit code $rc"
grep -q "image size" "$T/log" || fail "bad size message: $(cat "$T/log")"
"$FFVO" synth --out "$T/bad" --split dev > "$T/log" 2>&1 && fail "accepted --split dev"
grep -q "split" "$T/log" || fail "bad split message: $(cat "$T/log")"
"$FFVO" synth --out /proc/ffvo_no/seq --frames 1 --width 32 --height 16 > "$T/log" 2>&1 && fail "wrote into /proc"
grep -q "/proc/ffvo_no" "$T/log" || fail "unwritable message does not name the folder: $(cat "$T/log")"
echo "synth_cli: ok"
