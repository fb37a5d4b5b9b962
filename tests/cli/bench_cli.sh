#!/usr/bin/env bash
# `ffvo bench` on the tiny golden model (f32 and int8 blobs from `ffvo convert`): the JSON summary
# has every field with sane values (per-frame median >= min > 0, one entry per timed run, peak
# RSS, the GEMM peak of the blob's compute type), --input / --dump round-trip a frames file to
# the network outputs, --roofline reports every part of the network with the analytic FLOPs of
# the tiny config, and bad blobs or arguments fail with a clear message naming the problem.
set -euo pipefail
ffvo=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

for p in f32 int8; do
  "$ffvo" convert "$src/tests/data/golden/tiny_ffvo.safetensors" --out "$tmp/tiny_$p.ffvo" --precision $p > /dev/null
done

"$ffvo" bench "$tmp/tiny_int8.ffvo" --frames 3 --width 112 --height 42 --warmup 1 --iters 3 --threads 1 \
  --json > "$tmp/int8.json"
"$ffvo" bench "$tmp/tiny_f32.ffvo" --frames 2 --width 112 --height 42 --iters 2 --threads 2 --no-peak \
  --json > "$tmp/f32.json"
"$py" - "$tmp/int8.json" "$tmp/f32.json" <<'PY'
import json, sys
def check(path, prec, frames, iters, threads, peak_kind, peak_measured):
    j = json.load(open(path))
    need = ["blob", "blob_mib", "precision", "attention", "isa", "gemm_kernel_s8", "attention_kernel",
            "gemm_layers", "input", "frames", "width", "height", "threads", "warmup", "iters", "load_s",
            "per_frame_ms_median", "per_frame_ms_min", "chunk_ms_median", "chunk_ms_min", "chunk_ms_runs",
            "cpu_s_per_chunk", "stage_ms_median", "rss_after_load_mib", "peak_rss_mib",
            "arena_high_water_mib", "gemm_peak"]
    miss = [k for k in need if k not in j]
    assert not miss, f"{path}: missing {miss}"
    assert j["precision"] == prec, j["precision"]
    assert (j["frames"], j["width"], j["height"], j["iters"], j["threads"]) == (frames, 112, 42, iters, threads), j
    assert len(j["chunk_ms_runs"]) == iters, j["chunk_ms_runs"]
    assert 0 < j["per_frame_ms_min"] <= j["per_frame_ms_median"], j
    assert abs(j["chunk_ms_min"] - min(j["chunk_ms_runs"])) < 1e-6, j
    assert abs(j["per_frame_ms_min"] * frames - j["chunk_ms_min"]) < 1e-6, j
    assert j["peak_rss_mib"] >= j["rss_after_load_mib"] > 0, j
    assert set(j["stage_ms_median"]) == {"encoder", "decoder", "heads", "pose_decoder"}, j
    assert j["stage_ms_median"]["encoder"] > 0 and j["stage_ms_median"]["pose_decoder"] > 0, j
    layers = j["gemm_layers"]
    assert (layers["s8"] > 0) == (prec == "int8"), layers
    pk = j["gemm_peak"]
    assert pk["kind"] in peak_kind, pk
    if peak_measured:
        assert pk["gops"] is None or (pk["gops"] > 0 and pk["gops_before"] > 0 and pk["gops_after"] > 0), pk
    else:
        assert pk["gops"] is None, pk
# The int8 peak is the loop of the kernel family this CPU runs (peak.h: peak_for_gemm).
INT8_PEAKS = {"amx_int8", "avx512_vnni_u8s8", "avx512_s16", "avx2_u8s8", "avx2_s16", "sse2_f32",
              "neon_sdot", "neon_s8", "neon_fma_f32"}
check(sys.argv[1], "int8", 3, 3, 1, INT8_PEAKS, True)
check(sys.argv[2], "f32", 2, 2, 2, {"none"}, False)
PY

# --roofline: every part with counted FLOPs, bytes, a positive finite bound, the measured time and
# their ratio; the encoder's GEMM and the decoder blocks' attention FLOPs equal the analytic counts
# of the tiny config (2·M·N·K per layer; 4·n_q·n_kv·dim per attention), T = 3 at 112x42. Two
# threads: the frame-parallel encoder and heads run their GEMMs on pool workers.
"$ffvo" bench "$tmp/tiny_int8.ffvo" --frames 3 --width 112 --height 42 --warmup 1 --iters 1 --threads 2 \
  --roofline --json > "$tmp/roof.json"
"$py" - "$tmp/roof.json" "$src/tests/data/golden/tiny_ffvo.safetensors" <<'PY'
import json, math, struct, sys
j = json.load(open(sys.argv[1]))
raw = open(sys.argv[2], "rb").read()
cfg = json.loads(json.loads(raw[8:8 + struct.unpack("<Q", raw[:8])[0]])["__metadata__"]["ffvo_config"])
r = j["roofline"]
for k in ["cpu", "threads", "read_bandwidth_gbs", "peaks", "parts", "total"]:
    assert k in r, f"roofline lacks {k}: {r}"
assert r["read_bandwidth_gbs"] > 0 and r["cpu"], r
assert r["peaks"] and all(p["gops"] > 0 for p in r["peaks"].values()), r["peaks"]
parts = ["encoder", "decoder_frame", "decoder_global", "heads", "pose_decoder", "other"]
assert set(r["parts"]) == set(parts), r["parts"].keys()
fields = ["gemm_gflop", "attention_gflop", "mb", "bound_ms", "measured_ms", "ratio", "pct_of_peak", "bound_by"]
for name in parts[:5] + ["total"]:
    p = r["total"] if name == "total" else r["parts"][name]
    miss = [f for f in fields if f not in p]
    assert not miss, f"{name}: missing {miss}"
    assert p["gemm_gflop"] > 0 and p["mb"] > 0, (name, p)
    assert p["bound_ms"] > 0 and math.isfinite(p["bound_ms"]) and p["measured_ms"] > 0, (name, p)
    assert p["ratio"] >= 0.05 and math.isfinite(p["ratio"]), (name, p)
    assert abs(p["ratio"] * p["pct_of_peak"] - 100) < 1e-6 * p["ratio"] * p["pct_of_peak"] + 1e-9, (name, p)
    assert p["bound_by"] in ("compute", "memory"), (name, p)
for name in ["encoder", "decoder_frame", "decoder_global", "pose_decoder"]:
    assert r["parts"][name]["attention_gflop"] > 0, (name, r["parts"][name])
tot = r["total"]
for f in ["gemm_gflop", "attention_gflop", "mb"]:
    s = sum(r["parts"][n][f] for n in parts)
    assert abs(tot[f] - s) <= 1e-9 * s + 1e-12, (f, tot[f], s)
assert abs(tot["bound_ms"] - sum(r["parts"][n]["bound_ms"] or 0 for n in parts)) < 1e-6 * tot["bound_ms"], tot
assert sum(r["parts"][n]["measured_ms"] for n in parts) <= tot["measured_ms"] * (1 + 1e-9) + 1e-6, r
# Analytic FLOPs of the tiny config.
T, H, W, p = 3, 42, 112, cfg["patch_size"]
P = (H // p) * (W // p)
def block_gemm(rows, d, mlp):  # qkv (3d x d), proj (d x d), fc1 (mlp x d), fc2 (d x mlp)
    return 2 * rows * (3 * d * d + d * d + mlp * d + d * mlp)
s_enc, d_enc = 1 + cfg["enc_registers"] + P, cfg["enc_dim"]
enc = T * (2 * P * d_enc * 3 * p * p + cfg["enc_depth"] * block_gemm(s_enc, d_enc, cfg["enc_mlp_dim"]))
got = r["parts"]["encoder"]["gemm_gflop"] * 1e9
assert abs(got - enc) < 0.5, f"encoder GEMM FLOPs {got} != analytic {enc}"
enc_attn = T * cfg["enc_depth"] * 4 * s_enc * s_enc * d_enc
assert abs(r["parts"]["encoder"]["attention_gflop"] * 1e9 - enc_attn) < 0.5, r["parts"]["encoder"]
S, d, nblk = cfg["dec_registers"] + P, cfg["dec_dim"], cfg["dec_depth"] // 2
dec_gemm = nblk * block_gemm(T * S, d, cfg["dec_mlp_dim"])
for name, attn in [("decoder_frame", nblk * T * 4 * S * S * d), ("decoder_global", nblk * 4 * (T * S) ** 2 * d)]:
    q = r["parts"][name]
    assert abs(q["gemm_gflop"] * 1e9 - dec_gemm) < 0.5, (name, q["gemm_gflop"] * 1e9, dec_gemm)
    assert abs(q["attention_gflop"] * 1e9 - attn) < 0.5, (name, q["attention_gflop"] * 1e9, attn)
PY
out=$("$ffvo" bench "$tmp/tiny_int8.ffvo" --frames 2 --width 112 --height 42 --iters 1 --roofline)
echo "$out" | grep -q "^  decoder_global " || fail "text roofline lacks the decoder_global row: $out"
echo "$out" | grep -q "^roofline: .*GB/s" || fail "text roofline lacks the bandwidth line: $out"

# Text output.
out=$("$ffvo" bench "$tmp/tiny_int8.ffvo" --frames 1 --width 112 --height 42 --iters 1 --no-peak)
echo "$out" | grep -q "^per frame: .* ms median" || fail "text output lacks the per-frame line: $out"

# --input / --dump: the outputs of the given frames, shaped (T, H, W, 3) etc.
"$py" - "$tmp/frames.safetensors" <<'PY'
import json, struct, sys
import numpy as np
x = np.random.default_rng(0).uniform(0, 1, (2, 3, 42, 112)).astype("<f4")
h = json.dumps({"frames": {"dtype": "F32", "shape": list(x.shape), "data_offsets": [0, x.nbytes]}}).encode()
open(sys.argv[1], "wb").write(struct.pack("<Q", len(h)) + h + x.tobytes())
PY
"$ffvo" bench "$tmp/tiny_f32.ffvo" --input "$tmp/frames.safetensors" --iters 1 --warmup 0 --no-peak \
  --dump "$tmp/out.safetensors" --json > "$tmp/dump.json"
"$py" - "$tmp/out.safetensors" "$tmp/dump.json" <<'PY'
import json, struct, sys
import numpy as np
data = open(sys.argv[1], "rb").read()
n = struct.unpack("<Q", data[:8])[0]
h = json.loads(data[8:8 + n])
shapes = {k: v["shape"] for k, v in h.items()}
assert shapes["local_points"] == [2, 42, 112, 3] and shapes["conf"] == [2, 42, 112], shapes
assert shapes["poses"] == [2, 4, 4] and shapes["pi3_poses"] == [2, 4, 4], shapes
b, e = h["local_points"]["data_offsets"]
z = np.frombuffer(data[8 + n + b:8 + n + e], "<f4").reshape(2, 42, 112, 3)[..., 2]
assert np.isfinite(z).all() and (z > 0).all(), "depths must be finite and positive"
b, e = h["poses"]["data_offsets"]
p = np.frombuffer(data[8 + n + b:8 + n + e], "<f4").reshape(2, 4, 4)
r = p[:, :3, :3].astype(np.float64)
assert np.abs(r @ r.transpose(0, 2, 1) - np.eye(3)).max() < 1e-4, "pose rotations not orthonormal"
j = json.load(open(sys.argv[2]))
assert (j["frames"], j["width"], j["height"]) == (2, 112, 42) and j["input"].endswith("frames.safetensors"), j
PY
[ -z "$(find "$tmp" -name '*.tmp.*')" ] || fail "partial files left behind"

# Bad input: exit code and a message naming the problem.
expect_fail() {  # code pattern command...
  local code=$1 pat=$2; shift 2
  set +e; out=$("$@" 2>&1); rc=$?; set -e
  [ $rc = "$code" ] || fail "expected exit $code, got $rc: $*: $out"
  echo "$out" | grep -q -- "$pat" || fail "message lacks '$pat': $out"
}
head -c 3000 "$tmp/tiny_int8.ffvo" > "$tmp/trunc.ffvo"
expect_fail 1 "trunc.ffvo" "$ffvo" bench "$tmp/trunc.ffvo" --frames 1 --width 112 --height 42
printf 'not a weight blob at all, just some text\n' > "$tmp/text.ffvo"
expect_fail 1 "text.ffvo" "$ffvo" bench "$tmp/text.ffvo"
expect_fail 1 "missing.ffvo" "$ffvo" bench "$tmp/missing.ffvo"
expect_fail 1 "frames.safetensors" "$ffvo" bench "$tmp/tiny_f32.ffvo" --input "$tmp/tiny_f32.ffvo.frames.safetensors"
expect_fail 1 "leave out --frames" "$ffvo" bench "$tmp/tiny_f32.ffvo" --input "$tmp/frames.safetensors" --frames 2
expect_fail 1 "multiple" "$ffvo" bench "$tmp/tiny_f32.ffvo" --width 113 --height 42 --no-peak
expect_fail 1 "--iters" "$ffvo" bench "$tmp/tiny_f32.ffvo" --iters 0
expect_fail 1 "--frames" "$ffvo" bench "$tmp/tiny_f32.ffvo" --frames 0
expect_fail 1 "leave out --no-peak" "$ffvo" bench "$tmp/tiny_f32.ffvo" --roofline --no-peak
expect_fail 2 "unknown option --frobnicate" "$ffvo" bench "$tmp/tiny_f32.ffvo" --frobnicate
expect_fail 2 "need exactly one" "$ffvo" bench
echo "bench_cli: all checks passed"
