// AMX int8 GEMM (TDPBUSD: u8 × s8, int32 accumulation), the default S8 path where the CPU has
// AMX-INT8 (FFVO_AMX=0 or set_amx_enabled(false) turns it off): the same int32 sums as the VNNI
// kernel, bit for bit.
// Tiles: tmm0..3 = C (2 × 2 blocks of 16 rows × 16 int32 columns), tmm4..5 = A (16 rows ×
// 64 u8 = 16 k groups), tmm6..7 = B (16 k groups × 16 columns × 4 s8, read straight from the
// packed S8 panel at its 256-byte group stride). A 32-row block covers the 64-column panel in
// two 32-column halves; K is walked in steps of 16 groups, and the remaining < 16 groups are done
// by the VNNI micro-tile. A last partial 32-row block runs on a zero-padded copy of its rows.
// The file is built with the *_bf16 flags (the VNNI tail and the AVX-512 epilogue need them);
// the AMX instructions are inline assembly and need no compiler flag.
// GCC 12 warns inside its own AVX-512 intrinsic headers (the `__Y = __Y` idiom, GCC PR 105593).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>

#include <string.h>

#include "amx_tiles.h"
#include "gemm_asm_avx512.h"
#include "gemm_epilogue_avx512.h"
#include "isa_local.h"

namespace ffvo {
namespace gemm_detail {
namespace {

constexpr int64_t kAmxRows = 32;
constexpr int64_t kGroupsPerStep = 16;  // 64 k per TDPBUSD

bool amx_permitted() {
  const CpuFeatures& f = cpu_features();
  return f.amx_int8 && amx_tiles_permitted();
}

// acc[32][64] (int32, row stride 256 bytes) = A rows × the panel's first `steps`·16 groups.
void amx_block(const uint8_t* a, int64_t lda, const int8_t* w, int64_t steps, int32_t* acc) {
  for (int half = 0; half < 2; ++half) {
    const int8_t* wh = w + 128 * half;  // columns 32·half .. 32·half + 31
    __asm__ volatile("tilezero %%tmm0\n\ttilezero %%tmm1\n\ttilezero %%tmm2\n\ttilezero %%tmm3" ::);
    for (int64_t s = 0; s < steps; ++s) {
      const uint8_t* a0 = a + s * 64;
      const uint8_t* a1 = a0 + 16 * lda;
      const int8_t* b0 = wh + s * kGroupsPerStep * 256;
      const int8_t* b1 = b0 + 64;
      __asm__ volatile(
          "tileloadd (%[a0],%[lda],1), %%tmm4\n\t"
          "tileloadd (%[a1],%[lda],1), %%tmm5\n\t"
          "tileloadd (%[b0],%[ldb],1), %%tmm6\n\t"
          "tileloadd (%[b1],%[ldb],1), %%tmm7\n\t"
          "tdpbusd %%tmm6, %%tmm4, %%tmm0\n\t"
          "tdpbusd %%tmm7, %%tmm4, %%tmm1\n\t"
          "tdpbusd %%tmm6, %%tmm5, %%tmm2\n\t"
          "tdpbusd %%tmm7, %%tmm5, %%tmm3\n\t"
          :
          : [a0] "r"(a0), [a1] "r"(a1), [b0] "r"(b0), [b1] "r"(b1), [lda] "r"(lda),
            [ldb] "r"(int64_t(256))
          : "memory");
    }
    int32_t* c0 = acc + 32 * half;
    int32_t* c2 = c0 + 16 * 64;
    __asm__ volatile(
        "tilestored %%tmm0, (%[c0],%[ldc],1)\n\t"
        "tilestored %%tmm1, (%[c1],%[ldc],1)\n\t"
        "tilestored %%tmm2, (%[c2],%[ldc],1)\n\t"
        "tilestored %%tmm3, (%[c3],%[ldc],1)\n\t"
        :
        : [c0] "r"(c0), [c1] "r"(c0 + 16), [c2] "r"(c2), [c3] "r"(c2 + 16), [ldc] "r"(int64_t(256))
        : "memory");
  }
}

// The < 16 K groups past the AMX steps (VNNI micro-tile) and the epilogue of rows
// [m + r, m + r + mr) of a block whose AMX sums are in acc.
void finish_block(const GemmArgs& g, const uint8_t* pan, const int8_t* w, const uint8_t* a,
                  int64_t m, int rows, int64_t tail0, int64_t groups, int64_t n0, int64_t cols,
                  int32_t* acc) {
  for (int r = 0; r < rows; r += 6) {
    const int mr = rows - r < 6 ? rows - r : 6;
    if (tail0 < groups) {
      const uint8_t* rp[6];
      tile_rows(a + (m + r) * g.lda + 4 * tail0, g.lda, mr, rp);
      tile_asm_u8s8(rp, reinterpret_cast<const uint8_t*>(w + tail0 * 256), groups - tail0,
                    acc + r * 64, 0);
    }
    finish_s8_tile_avx512(g, pan, m + r, mr, n0, cols, acc + r * 64);
  }
}

void panel(const GemmArgs& g, int64_t p, int64_t m0, int64_t m1) {
  const uint8_t* pan = g.w + size_t(p) * g.panel_bytes;
  const int8_t* w = reinterpret_cast<const int8_t*>(pan + kS8WeightOff);
  const uint8_t* a = static_cast<const uint8_t*>(g.a);
  const int64_t groups = k_pad4(g.k) / 4, steps = groups / kGroupsPerStep;
  const int64_t tail0 = steps * kGroupsPerStep;
  const int64_t n0 = p * kPanelN, cols = g.n - n0 < kPanelN ? g.n - n0 : kPanelN;
  alignas(64) int32_t acc[(kAmxRows + 6) * 64];  // + 6: the VNNI tail's last tile writes 6 rows
  if (steps == 0) {  // K < 64: the VNNI kernel
    GemmKernel vnni;
    gemm_kernels_vnni(WeightType::S8, &vnni);
    vnni.fn(g, p, m0, m1);
    return;
  }
  amx::configure_tiles();
  int64_t m = m0;
  for (; m + kAmxRows <= m1; m += kAmxRows) {
    amx_block(a + m * g.lda, g.lda, w, steps, acc);
    finish_block(g, pan, w, a, m, int(kAmxRows), tail0, groups, n0, cols, acc);
  }
  if (m < m1) {
    // A partial block (e.g. 21 of a frame's 85 tokens) through AMX on a zero-padded copy of
    // its rows: the VNNI kernel took ~1/5 of a small network's GEMM time for them.
    const int rows = int(m1 - m);
    const int64_t bytes = steps * 64;  // the K the AMX steps read
    thread_local isa_local::AlignedBuf scratch;
    uint8_t* padded = scratch.get<uint8_t>(size_t(kAmxRows * bytes));
    memset(padded + rows * bytes, 0, size_t((kAmxRows - rows) * bytes));
    for (int r = 0; r < rows; ++r) memcpy(padded + r * bytes, a + (m + r) * g.lda, size_t(bytes));
    amx_block(padded, bytes, w, steps, acc);
    finish_block(g, pan, w, a, m, rows, tail0, groups, n0, cols, acc);
  }
  amx::release_tiles();
}

}  // namespace

bool gemm_kernel_u8s8_amx(GemmKernel* out) {
  if (!amx_permitted()) return false;
  *out = {panel, "gemm_u8s8_s32_32x32c4_amx", AKind::U8, int(kAmxRows)};
  return true;
}

}  // namespace gemm_detail
}  // namespace ffvo
