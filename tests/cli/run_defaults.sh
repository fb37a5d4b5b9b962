#!/usr/bin/env bash
# Model defaults from the blob (issue 17 §1): `ffvo convert --native-width/--default-*` stores
# them, `ffvo defaults` shows and sets them (metadata only: the weights stay byte for byte),
# `ffvo run` uses them and says so, its own flags win, and a blob without them falls back to the
# built-in defaults. Bad values are refused and leave the blob as it was. Tiny golden model.
set -euo pipefail
ffvo=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
ck="$src/tests/data/golden/tiny_ffvo.safetensors"

"$ffvo" synth --out "$tmp/seq" --seed 3 --split test --frames 24 --width 224 --height 70 --supersample 1 > /dev/null
"$ffvo" convert "$ck" --out "$tmp/plain.ffvo" --precision int8 | grep -q "run defaults: none" || fail "convert: defaults"
"$ffvo" convert "$ck" --out "$tmp/with.ffvo" --precision int8 --native-width 112 --default-chunk 12 \
  --default-overlap 6 --default-conf 0.2 | grep -q "native_input_width 112" || fail "convert did not store the width"
"$ffvo" defaults "$tmp/plain.ffvo" | grep -q "run defaults: none" || fail "plain blob should have no defaults"
"$ffvo" defaults "$tmp/with.ffvo" | grep -q "native_input_width 112, default_chunk 12, default_overlap 6, default_conf_threshold 0.2" \
  || fail "ffvo defaults does not show the stored values"

manifest_has() { grep -q "$2" "$1/manifest.json" || fail "$1/manifest.json: no $2"; }
run() { local out=$1; shift; "$ffvo" run "$tmp/seq" --out "$tmp/$out" --threads 2 --no-map --no-loops "$@" 2> "$tmp/$out.log"; }

# Without keys: the built-in defaults, said as such.
run plain --model "$tmp/plain.ffvo"
grep -q "settings: width 518 (built-in default; the model names none), chunk 120 (built-in" "$tmp/plain.log" \
  || { cat "$tmp/plain.log"; fail "no built-in settings line"; }
manifest_has "$tmp/plain" '"network_input": "518x'
# With keys: the model's, said as such.
run with --model "$tmp/with.ffvo"
grep -q "settings: width 112 (from the model), chunk 12 (from the model), overlap 6 (from the model), conf 0.2 (from the model)" \
  "$tmp/with.log" || { cat "$tmp/with.log"; fail "no from-the-model settings line"; }
manifest_has "$tmp/with" '"network_input": "112x'
manifest_has "$tmp/with" '"chunk_size": 12'
manifest_has "$tmp/with" '"chunks": 3'
# Flags win over the model.
run flags --model "$tmp/with.ffvo" --width 224 --chunk 8 --overlap 4 --conf 0.5
grep -q "settings: width 224 (--width), chunk 8 (--chunk), overlap 4 (--overlap), conf 0.5 (--conf)" "$tmp/flags.log" \
  || { cat "$tmp/flags.log"; fail "flags did not win"; }
manifest_has "$tmp/flags" '"network_input": "224x'

# `ffvo defaults` on the plain blob gives the converter's blob: same weights, same run.
"$ffvo" defaults "$tmp/plain.ffvo" --native-width 112 --default-chunk 12 --out "$tmp/set.ffvo" > /dev/null
"$ffvo" defaults "$tmp/set.ffvo" --default-overlap 6 --default-conf 0.2 > /dev/null   # in place, keeps the others
"$ffvo" defaults "$tmp/set.ffvo" | grep -q "native_input_width 112, default_chunk 12, default_overlap 6, default_conf_threshold 0.2" \
  || fail "in-place update lost a key"
tensors() { "$ffvo" inspect "$1" --json | sed -n '/"tensors"/,$p' | grep -v '"offset"'; }
[ "$(tensors "$tmp/plain.ffvo")" = "$(tensors "$tmp/set.ffvo")" ] || fail "ffvo defaults changed a tensor"
"$ffvo" inspect "$tmp/set.ffvo" --verify > /dev/null || fail "rewritten blob does not verify"
run set --model "$tmp/set.ffvo"
cmp "$tmp/with/poses_kitti.txt" "$tmp/set/poses_kitti.txt" || fail "same weights and settings, other poses"

# Bad values: refused with the key named, the blob unchanged.
cp "$tmp/set.ffvo" "$tmp/before.ffvo"
for bad in "--native-width 100" "--default-overlap 7" "--default-conf 1.5" "--default-chunk x"; do
  # shellcheck disable=SC2086
  if "$ffvo" defaults "$tmp/set.ffvo" $bad 2> "$tmp/bad.log"; then fail "accepted $bad"; fi
  grep -q "error" "$tmp/bad.log" || fail "$bad: no error message"
  cmp "$tmp/set.ffvo" "$tmp/before.ffvo" || fail "$bad changed the blob"
done
grep -q "default_conf_threshold 1.5 is outside \[0, 1)" <("$ffvo" defaults "$tmp/set.ffvo" --default-conf 1.5 2>&1 || true) \
  || fail "the conf error does not name the key"
echo ok
