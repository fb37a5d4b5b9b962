// Packed linear layers (y = x·Wᵀ + b, PyTorch nn.Linear) with ISA dispatch and a fused epilogue.
//
// Weights come as W[N][K] row-major (nn.Linear layout) in one of four storage types:
//   F32   f32 FMA.
//   F16   storage only: converted to f32 in registers (F16C), f32 FMA. No fp16 arithmetic.
//   BF16  two paths (set_bf16_path): "dot" rounds the activations to bf16 and multiplies with
//         vdpbf16ps (f32 accumulation; Bf16 ISA level only); "widen" widens the weights to f32
//         in registers (exact) and keeps the activations f32 (f32 FMA). Below the Bf16 level
//         it is always "widen". By default "dot" is used on non-Intel CPUs (Zen 4/5: vdpbf16ps
//         ≈ 2× FMA) and "widen" on Intel ones, where vdpbf16ps measured ~3.5× slower per
//         instruction than FMA (docs/perf_gemm.md), so widening is faster there.
//   S8    symmetric per output channel, W ≈ w_scale[n]·q[n][k]. Activations are quantized per
//         token to u8 with a zero point (quant_rows.h); int32 accumulation over the WHOLE K
//         (no 32-wide blocks), the zero-point correction zero[m]·colsum[n] is exact int32,
//         and each output is dequantized once: y = a_scale[m]·w_scale[n]·acc.
//
// Packed layout (the same for every x86 ISA level, so one packed blob serves all of them): the
// N outputs are cut into panels of kPanelN = 64 columns (the last one zero-padded), and each
// panel is self-contained, 64-byte aligned, in this order:
//   S8:   [int32 colsum ×64][f32 w_scale ×64][f32 bias ×64][int8 W: K4/4 groups × 64 cols × 4]
//   BF16: [f32 bias ×64][bf16 W: K2/2 pairs × 64 cols × 2]
//   F16:  [f32 bias ×64][f16 W: K × 64 cols]
//   F32:  [f32 bias ×64][f32 W: K × 64 cols]
// where K4 = K rounded up to 4 and K2 = K rounded up to 2 (padding weights are zero, padding
// columns have zero weight, scale, bias and colsum). A missing bias is stored as zeros.
// packed_layout_tag() names the layout ("PACK_S8_NR64_K4_V1", ...) for the weight blob.
//
// Results are bitwise independent of the thread count: every output element is computed by
// one task, over K in a fixed order. Results may differ between ISA levels (within the float
// tolerance; the S8 int32 accumulators are bit-exact at every level).
//
// Scratch (quantized / bf16-rounded activations) comes from a per-thread buffer that grows to
// the high-water mark and is then reused: after one warm-up call per shape, linear() does not
// allocate. FFVO_VERBOSE=1 logs the kernel chosen for each weight type once.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/quant_rows.h"
#include "ffvo/runtime/thread_pool.h"

namespace ffvo {

enum class WeightType : uint8_t { F32 = 0, F16 = 1, BF16 = 2, S8 = 3 };
const char* weight_type_name(WeightType t);

constexpr int64_t kPanelN = 64;      // output columns per packed panel
constexpr size_t kPackAlign = 64;    // alignment of the packed buffer and of every panel

// Layout name for a blob directory, e.g. "PACK_S8_NR64_K4_V1". The isa argument is there for
// layouts that will differ per ISA (AMX, ARM i8mm); today every x86 level shares one layout.
const char* packed_layout_tag(WeightType t, Isa isa = active_isa());
// Bytes of the packed form of an [N][K] weight (panel headers and padding included).
size_t packed_linear_bytes(WeightType t, int64_t n, int64_t k);

// A packed layer. Owns its bytes (pack_linear) or views external ones (view_packed_linear,
// e.g. an mmap'ed blob, which must outlive the view). Cheap to move, not copyable.
class PackedLinear {
 public:
  PackedLinear() = default;
  PackedLinear(PackedLinear&&) noexcept = default;
  PackedLinear& operator=(PackedLinear&&) noexcept = default;
  PackedLinear(const PackedLinear&) = delete;
  PackedLinear& operator=(const PackedLinear&) = delete;

  WeightType type() const { return type_; }
  int64_t n() const { return n_; }
  int64_t k() const { return k_; }
  int64_t n_panels() const { return (n_ + kPanelN - 1) / kPanelN; }
  size_t panel_bytes() const { return panel_bytes_; }
  const uint8_t* data() const { return data_; }
  size_t bytes() const { return bytes_; }
  bool owns_data() const { return owner_ != nullptr; }
  bool empty() const { return data_ == nullptr; }
  const uint8_t* panel(int64_t p) const { return data_ + size_t(p) * panel_bytes_; }
  // S8 only: every weight is in [-64, 64], so u8 x s8 pair sums fit int16 and the AVX2
  // vpmaddubsw kernel is exact (narrow_s8_weights below). Found by a scan when packed or viewed.
  bool s8_narrow() const { return s8_narrow_; }

 private:
  friend PackedLinear pack_linear(WeightType, const void*, int64_t, int64_t, const float*,
                                  const float*, ThreadPool*);
  friend PackedLinear view_packed_linear(WeightType, int64_t, int64_t, const void*, size_t,
                                         const std::string&, const std::string&);
  friend PackedLinear narrow_s8_weights(const PackedLinear&, ThreadPool*);
  struct FreeAligned { void operator()(uint8_t* p) const; };
  WeightType type_ = WeightType::F32;
  int64_t n_ = 0, k_ = 0;
  size_t panel_bytes_ = 0, bytes_ = 0;
  bool s8_narrow_ = false;
  const uint8_t* data_ = nullptr;
  std::unique_ptr<uint8_t, FreeAligned> owner_;
};

// Packs W[N][K] (row-major, element type t; S8 weights are int8 with w_scale[N] required;
// bias[N] optional, may be null). Multi-threaded over panels when pool is given.
// Throws ffvo::Error for bad shapes (N, K <= 0; S8 with K > 65536, where int32 could overflow)
// or a missing S8 scale.
PackedLinear pack_linear(WeightType t, const void* w, int64_t n, int64_t k, const float* w_scale,
                         const float* bias, ThreadPool* pool);
// Same, into caller memory: dst must be kPackAlign-aligned and hold dst_bytes >=
// packed_linear_bytes(t, n, k) (checked; throws ffvo::Error). For writing packed blobs.
void pack_linear_into(void* dst, size_t dst_bytes, WeightType t, const void* w, int64_t n,
                      int64_t k, const float* w_scale, const float* bias, ThreadPool* pool);
// A zero-copy view of already packed bytes. Checks that `tag` is this build's layout for t,
// that bytes == packed_linear_bytes(t, n, k) and that data is kPackAlign-aligned; otherwise
// throws ffvo::Error naming `what` (e.g. "model.blob: tensor blocks.3.mlp.fc1.weight").
PackedLinear view_packed_linear(WeightType t, int64_t n, int64_t k, const void* data, size_t bytes,
                                const std::string& tag, const std::string& what);

// Narrow int8 weights (issue 15 §2). On x86 CPUs without VNNI the fast int8 instruction is
// vpmaddubsw, whose int16 pair sums saturate for full-range u8 x s8 (the silent error of other
// runtimes' AVX2 int8 paths). With every |w| <= 64 they cannot, and the AVX2 kernel runs about
// twice the rate of the exact int16-widening one. narrow_s8_weights() returns an owned copy of
// an S8 layer in which every column whose max |q| exceeds 64 is requantized to
// q' = rint(q / 2) (round half to even), w_scale' = 2 w_scale, colsum' recomputed; columns that
// already fit are copied unchanged (a layer that fits is copied whole). The cost is one bit of
// weight precision in those columns; activations keep all 8 bits. Non-S8 layers: ffvo::Error.
PackedLinear narrow_s8_weights(const PackedLinear& w, ThreadPool* pool);
// FFVO_INT8_NARROW, read once: auto (default), 0 (Off), 1 (On), all (On, and loaders narrow
// the layers they would otherwise keep full-range too: a diagnostic, see model/src/weights.cpp).
enum class S8NarrowMode : uint8_t { Auto = 0, Off = 1, On = 2, All = 3 };
S8NarrowMode s8_narrow_mode();
// Whether loaders should narrow S8 layers on this CPU: forced by Off / On / All; under Auto on
// exactly where the int8 GEMM would otherwise run the int16-widening kernel, i.e. x86 at the
// AVX2 level (no AVX-512). Narrow layers give the same int32 sums at every ISA level, so a
// narrowed model computes alike everywhere.
bool s8_narrow_preferred();

enum class Activation : uint8_t { None = 0, Gelu = 1 /* exact: 0.5·x·(1+erf(x/√2)) */, Relu = 2 };

// Applied to every output while it is stored, in this order:
//   y = acc·dequant + bias[n]            (bias from the packed panels)
//   y = act(y)
//   y = residual[m][n] + (gamma ? gamma[n] : 1)·y     when residual != null (LayerScale + skip)
// and then written as f32 to C (when C != null) and/or as bf16 to bf16_out (when non-null).
// residual may alias C (in-place residual update): each element is read before it is written
// by the same task.
struct Epilogue {
  Activation act = Activation::None;
  const float* gamma = nullptr;      // [N], only used with residual
  const float* residual = nullptr;   // [M][ld_residual]
  int64_t ld_residual = 0;
  uint16_t* bf16_out = nullptr;      // [M][ld_bf16], optional second (or only) output
  int64_t ld_bf16 = 0;
};

// C[M][ldc] = epilogue(A[M][lda] · Wᵀ). `pool` may be null (serial); it must not be the pool
// whose task is calling linear() (ThreadPool::run is not re-entrant). A is f32 for every weight type (S8: quantized per
// token inside, BF16 at the Bf16 level: rounded to bf16 inside). C may be null when the
// epilogue writes bf16_out. M == 0 does nothing. Throws ffvo::Error on bad arguments
// (lda < K, ldc < N, empty layer).
void linear(const float* a, int64_t lda, int64_t m, const PackedLinear& w, float* c, int64_t ldc,
            const Epilogue& ep, ThreadPool* pool);

// S8 layers only: A already quantized (quantize_rows or the fused LayerNorm→quantize of the ops).
// a.k must equal w.k(); a.ld >= a.k_padded; rows padded with q = zero up to k_padded.
void linear_q(const QuantizedRows& a, const PackedLinear& w, float* c, int64_t ldc,
              const Epilogue& ep, ThreadPool* pool);

// Test / diagnostic hook: the exact int32 accumulators Σ_k (q[m][k] − zero[m])·w[n][k], computed
// by the active ISA's microkernel, before dequantization. acc[M][ld_acc].
void linear_q_s32(const QuantizedRows& a, const PackedLinear& w, int32_t* acc, int64_t ld_acc,
                  ThreadPool* pool);

// Per-token asymmetric u8 quantization, the format every int8 GEMM input uses. For each row:
//   lo = min(0, min_k x), hi = max(0, max_k x)      (0 is always exactly representable)
//   scale = (hi − lo) / 255, or 1 when hi == lo     (an all-zero row)
//   inv = 1 / scale;  zero = clamp(rint(−lo·inv), 0, 255)
//   q[k] = clamp(rint(x[k]·inv) + zero, 0, 255),  rint = round half to even (f32 arithmetic)
// and q[k] = zero for k in [K, k_padded). Bit-identical at every ISA level. `out` must have
// q/scale/zero buffers for M rows with out->ld >= quant_k_padded(K); its m/k/k_padded are set.
void quantize_rows(const float* x, int64_t ld, int64_t m, int64_t k, QuantizedRows* out,
                   ThreadPool* pool);

// Which BF16 path linear() takes at the Bf16 level (see the top of this file). Auto: by CPU
// vendor; the environment variable FFVO_BF16_DOT=1 (dot) or 0 (widen) overrides Auto.
enum class Bf16Path : uint8_t { Auto = 0, Dot = 1, Widen = 2 };
void set_bf16_path(Bf16Path p);

// Whether bf16 arithmetic (vdpbf16ps) is the fast way to compute on this CPU at the active ISA
// level: the choice the BF16 GEMM path makes (Dot), so true on AMD Zen 4/5 and false on Intel
// cores, where vdpbf16ps runs at about a third of the FMA instruction rate (docs/performance.md),
// and wherever the ISA has no bf16 instructions. The model picks its attention precision by it.
bool bf16_arithmetic_fast();

// S8 layers through AMX (TDPBUSD) at the Bf16 level when the CPU has AMX-INT8 and Linux grants
// the tile state: the same int32 sums as VNNI, bit for bit. On by default (docs/perf_gemm.md,
// "AMX"); FFVO_AMX=0 or set_amx_enabled(false) turns it off, for the AMX bf16 attention as well
// (cpu.h: set_amx_allowed). Returns whether the int8 GEMM will use AMX.
bool set_amx_enabled(bool on);

// Name of the microkernel linear() uses for t at the active ISA level, e.g.
// "gemm_u8s8_s32_6x64c4_vnni" (for logs and benchmarks).
const char* gemm_kernel_name(WeightType t);
// The microkernel linear() uses for this layer (S8: depends on s8_narrow()).
const char* gemm_kernel_name(const PackedLinear& w);

}  // namespace ffvo
