// BF16 flash attention on AMX (TDPBF16PS: bf16 pairs, f32 accumulation), the BF16 precision at
// the Bf16 level where the CPU has AMX-BF16 and Linux grants the tile state (FFVO_AMX=0 or
// set_amx_enabled(false) falls back to the vdpbf16ps kernel). Same rounding as the other BF16
// kernels (q, k, v and p to bf16; softmax, sums and the output in f32).
//
// Work unit: 32 queries (two 16-row A tiles) of one head, keys in steps of 128 (four sub-blocks
// of 32), head dims padded to a multiple of 32 with zeros:
//   scores  S[32][32·s] = Q · K^T   A = q rows (32 bf16 of one 32-dim chunk), B = K^T as
//                                   (k[j][2p], k[j][2p+1]) words, 16 dim pairs x 16 keys;
//   softmax online per query row in AVX-512 (max, e^x, sum), p written as bf16 rows;
//   values  Ob[32][hd] = P · V      A = p rows (32 keys), B = V as (v[2j'][c], v[2j'+1][c])
//                                   words, 16 key pairs x 16 dims;
//   O = alpha O + Ob in AVX-512 (the tiles hold one block's sums: rescaling needs memory).
// K and V of a head are packed once (by flash_schedule) into those B layouts, one 1 KiB tile
// after another, with the keys padded to a multiple of 32 by zeros; padded and out-of-window
// keys get score -inf. Inline assembly: no compiler flag needed for the AMX instructions; the
// file is built with the *_bf16 flags for the AVX-512 softmax and the bf16 conversions.
#include "vmath_avx512.h"  // first: it sets the diagnostics for the intrinsics

#include "amx_tiles.h"
#include "attn_flash_driver.h"
#include "attn_kernels.h"
#include "bf16_pack_avx512.h"
#include "ffvo/runtime/cpu.h"

namespace ffvo {
namespace kern {
namespace {

constexpr int kQ = 32;       // queries per tile
constexpr int kSub = 32;     // keys per sub-block
constexpr int kBlock = 128;  // keys per softmax step
constexpr int kTileWords = 256;  // one 16 x 64-byte tile in 32-bit words

struct Layout {
  int hd, dpad, ndc, ncc;  // head dim, padded to 32, its 32-dim chunks, 16-column chunks
  int64_t nsb;             // 32-key sub-blocks (keys padded to nsb * 32)
  size_t kw, vw;           // packed words per head
  explicit Layout(const AttentionArgs& a)
      : hd(a.head_dim), dpad((a.head_dim + 31) & ~31), ndc(dpad / 32), ncc(a.head_dim / 16),
        nsb((a.n_kv + kSub - 1) / kSub), kw(size_t(nsb) * 2 * size_t(ndc) * kTileWords),
        vw(size_t(nsb) * size_t(ncc) * kTileWords) {}
};

// 16 floats of row x from column c (zeros from column `hd` on, or for a null row).
inline __m512 load16(const float* x, int c, int hd) {
  return x && c < hd ? _mm512_loadu_ps(x + c) : _mm512_setzero_ps();
}

// K^T tiles: tile (sub-block sb, key half kh, dim chunk dc) holds word [p][col] =
// (k[j][32dc + 2p], k[j][32dc + 2p + 1]) for key j = 32 sb + 16 kh + col: each key's 32 dims
// become one row of 16 pairs, and 16 keys' rows are transposed into the tile. j0 and j1 are
// multiples of 16.
void pack_k(const float* k, int64_t ld, int64_t j0, int64_t j1, int64_t n_kv, const Layout& L,
            uint32_t* dst) {
  for (int64_t j = j0; j < j1; j += 16) {
    const int64_t sb = j / kSub, kh = (j % kSub) / 16;
    for (int dc = 0; dc < L.ndc; ++dc) {
      __m512i r[16];
      for (int col = 0; col < 16; ++col) {
        const float* row = j + col < n_kv ? k + (j + col) * ld : nullptr;  // padding keys: 0
        r[col] = adjacent_pairs_bf16(load16(row, 32 * dc, L.hd), load16(row, 32 * dc + 16, L.hd));
      }
      transpose16x16_epi32(r);
      uint32_t* t = dst + size_t((sb * 2 + kh) * L.ndc + dc) * kTileWords;
      for (int p = 0; p < 16; ++p) _mm512_storeu_si512(t + p * 16, r[p]);
    }
  }
}

// V tiles: tile (sub-block sb, column chunk cc) holds word [jp][col] = (v[32 sb + 2 jp][c],
// v[32 sb + 2 jp + 1][c]) for c = 16 cc + col. j0 and j1 are even.
void pack_v(const float* v, int64_t ld, int64_t j0, int64_t j1, int64_t n_kv, const Layout& L,
            uint32_t* dst) {
  for (int64_t j = j0; j < j1; j += 2) {
    const int64_t sb = j / kSub, jp = (j % kSub) / 2;
    const float* r0 = j < n_kv ? v + j * ld : nullptr;
    const float* r1 = j + 1 < n_kv ? v + (j + 1) * ld : nullptr;
    for (int cc = 0; cc < L.ncc; ++cc) {
      uint32_t* t = dst + size_t(sb * L.ncc + cc) * kTileWords + size_t(jp) * 16;
      _mm512_storeu_si512(t, pair_bf16(load16(r0, 16 * cc, L.hd), load16(r1, 16 * cc, L.hd)));
    }
  }
}

#define FFVO_TDP(b, a, c) "tdpbf16ps %%tmm" #b ", %%tmm" #a ", %%tmm" #c "\n\t"

// C tiles 0..3 += [A(a0); A(a1)] . [B(b0) B(b1)]: rows of a0 / a1 (16 x 64 bytes, stride lda),
// the 16 x 64-byte B tiles at b0 / b1 (stride ldb).
inline void tdp_2x2(const void* a0, const void* a1, int64_t lda, const void* b0, const void* b1,
                    int64_t ldb) {
  __asm__ volatile(
      "tileloadd (%[a0],%[lda],1), %%tmm4\n\t"
      "tileloadd (%[a1],%[lda],1), %%tmm5\n\t"
      "tileloadd (%[b0],%[ldb],1), %%tmm6\n\t"
      "tileloadd (%[b1],%[ldb],1), %%tmm7\n\t"
      FFVO_TDP(6, 4, 0) FFVO_TDP(7, 4, 1) FFVO_TDP(6, 5, 2) FFVO_TDP(7, 5, 3)
      :
      : [a0] "r"(a0), [a1] "r"(a1), [b0] "r"(b0), [b1] "r"(b1), [lda] "r"(lda), [ldb] "r"(ldb)
      : "memory");
}

// S[32][32] (row stride kBlock floats) = the tile's queries . one 32-key sub-block.
void scores_sub(const uint16_t* qb, int dpad, const uint32_t* kt, int ndc, float* s) {
  __asm__ volatile("tilezero %%tmm0\n\ttilezero %%tmm1\n\ttilezero %%tmm2\n\ttilezero %%tmm3" ::);
  const int64_t ldq = int64_t(dpad) * 2, ldk = 64;
  for (int dc = 0; dc < ndc; ++dc) {
    const uint16_t* a0 = qb + dc * 32;
    const uint16_t* a1 = a0 + 16 * dpad;
    const uint32_t* b0 = kt + size_t(dc) * kTileWords;
    const uint32_t* b1 = kt + size_t(ndc + dc) * kTileWords;
    tdp_2x2(a0, a1, ldq, b0, b1, ldk);
  }
  const int64_t lds = kBlock * 4;
  float* s2 = s + 16 * kBlock;
  __asm__ volatile(
      "tilestored %%tmm0, (%[c0],%[ldc],1)\n\t"
      "tilestored %%tmm1, (%[c1],%[ldc],1)\n\t"
      "tilestored %%tmm2, (%[c2],%[ldc],1)\n\t"
      "tilestored %%tmm3, (%[c3],%[ldc],1)\n\t"
      :
      : [c0] "r"(s), [c1] "r"(s + 16), [c2] "r"(s2), [c3] "r"(s2 + 16), [ldc] "r"(lds)
      : "memory");
}

// ob[32][16 cols] (row stride hd floats) for `pair` = 2 column chunks (cc, cc + 1) or 1:
// sum over the block's nsub sub-blocks of P (32 x 32 keys) . V tile.
void values_cols(const uint16_t* pb, const uint32_t* vt, int ncc, int nsub, int pair, float* ob,
                 int hd) {
  __asm__ volatile("tilezero %%tmm0\n\ttilezero %%tmm1\n\ttilezero %%tmm2\n\ttilezero %%tmm3" ::);
  const int64_t ldp = kBlock * 2, ldv = 64;
  for (int sb = 0; sb < nsub; ++sb) {
    const uint16_t* a0 = pb + sb * kSub;
    const uint16_t* a1 = a0 + 16 * kBlock;
    const uint32_t* b0 = vt + size_t(sb) * size_t(ncc) * kTileWords;
    if (pair == 2) {
      tdp_2x2(a0, a1, ldp, b0, b0 + kTileWords, ldv);
    } else {
      __asm__ volatile(
          "tileloadd (%[a0],%[lda],1), %%tmm4\n\t"
          "tileloadd (%[a1],%[lda],1), %%tmm5\n\t"
          "tileloadd (%[b0],%[ldb],1), %%tmm6\n\t"
          FFVO_TDP(6, 4, 0) FFVO_TDP(6, 5, 2)
          :
          : [a0] "r"(a0), [a1] "r"(a1), [b0] "r"(b0), [lda] "r"(ldp), [ldb] "r"(ldv)
          : "memory");
    }
  }
  const int64_t ldo = int64_t(hd) * 4;
  float* o2 = ob + 16 * hd;
  __asm__ volatile(
      "tilestored %%tmm0, (%[c0],%[ldc],1)\n\t"
      "tilestored %%tmm2, (%[c2],%[ldc],1)\n\t"
      :
      : [c0] "r"(ob), [c2] "r"(o2), [ldc] "r"(ldo)
      : "memory");
  if (pair == 2) {
    __asm__ volatile(
        "tilestored %%tmm1, (%[c1],%[ldc],1)\n\t"
        "tilestored %%tmm3, (%[c3],%[ldc],1)\n\t"
        :
        : [c1] "r"(ob + 16), [c3] "r"(o2 + 16), [ldc] "r"(ldo)
        : "memory");
  }
}

#undef FFVO_TDP

struct TileState {
  float m[kQ], l[kQ], alpha[kQ];
};

// Masks row i's scores outside [lo, hi) (block-relative) to -inf, then folds the row into the
// online softmax: new max, alpha = e^{scale (m - m')}, p = e^{scale s - scale m'} as bf16 into
// pb, l = alpha l + sum p. Rows fully masked so far keep m = -FLT_MAX (p exactly 0).
void softmax_row(float* s, int width, int64_t lo, int64_t hi, float scale, TileState& st, int i,
                 uint16_t* pb) {
  const __m512 ninf = _mm512_set1_ps(-INFINITY);
  __m512 mx = ninf;
  if (lo <= 0 && hi >= width) {  // every key of the block counts (the common case)
    for (int v = 0; v < width; v += 16) mx = _mm512_max_ps(mx, _mm512_loadu_ps(s + v));
  } else {
    for (int v = 0; v < width; v += 16) {
      __m512 x = _mm512_loadu_ps(s + v);
      const __m512i j = _mm512_add_epi32(_mm512_set1_epi32(v), _mm512_setr_epi32(
          0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
      const __mmask16 in = _mm512_cmpge_epi32_mask(j, _mm512_set1_epi32(int(lo))) &
                           _mm512_cmplt_epi32_mask(j, _mm512_set1_epi32(int(hi)));
      x = _mm512_mask_blend_ps(in, ninf, x);
      _mm512_storeu_ps(s + v, x);
      mx = _mm512_max_ps(mx, x);
    }
  }
  const float m_new = imax(st.m[i], _mm512_reduce_max_ps(mx));
  st.alpha[i] = expf((st.m[i] - m_new) * scale);
  st.m[i] = m_new;
  const __m512 vscale = _mm512_set1_ps(scale);
  // -m' scale, capped so that a fully masked row (m' = -FLT_MAX) with scale > 1 gives
  // -inf + FLT_MAX = -inf, never -inf + inf.
  const __m512 nsm = _mm512_set1_ps(imin(-m_new * scale, FLT_MAX));
  __m512 sum = _mm512_setzero_ps();
  for (int v = 0; v < width; v += 16) {
    const __m512 p = v512::exp_ps(_mm512_fmadd_ps(_mm512_loadu_ps(s + v), vscale, nsm));
    sum = _mm512_add_ps(sum, p);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(pb + v), (__m256i)_mm512_cvtneps_pbh(p));
  }
  st.l[i] = st.alpha[i] * st.l[i] + _mm512_reduce_add_ps(sum);
}

void amx_tile(const AttentionArgs& a, const Layout& L, int64_t b, int h, int64_t i0, int64_t nq,
              const uint32_t* kp, const uint32_t* vp, FlashScratch& sc) {
  const float* q = a.q + b * a.batch_q + i0 * a.ld_q + int64_t(h) * L.hd;
  float* out = a.o + b * a.batch_o + i0 * a.ld_o + int64_t(h) * L.hd;
  uint16_t* qb = sc.qt.get<uint16_t>(size_t(kQ) * size_t(L.dpad));
  for (int i = 0; i < kQ; ++i) {  // bf16 rows, zero past the head dim and the last query
    const float* row = i < nq ? q + i * a.ld_q : nullptr;
    for (int c = 0; c < L.dpad; c += 16) {
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(qb + i * L.dpad + c),
                          (__m256i)_mm512_cvtneps_pbh(load16(row, c, L.hd)));
    }
  }
  int64_t kv0, kv1;  // blocks start on a packed sub-block
  const bool windowed = tile_key_range(a, i0, nq, kSub, &kv0, &kv1);
  float* s = sc.s.get<float>(size_t(kQ) * kBlock);
  uint16_t* pb = sc.pb.get<uint16_t>(size_t(kQ) * kBlock);
  float* o = sc.ot.get<float>(size_t(2) * kQ * size_t(L.hd));
  float* ob = o + size_t(kQ) * size_t(L.hd);
  memset(o, 0, sizeof(float) * size_t(kQ) * size_t(L.hd));
  TileState st;
  for (int i = 0; i < kQ; ++i) {
    st.m[i] = -FLT_MAX;
    st.l[i] = 0.0f;
  }

  amx::configure_tiles();
  for (int64_t j0 = kv0; j0 < kv1; j0 += kBlock) {
    const int64_t nk = imin<int64_t>(kBlock, kv1 - j0);
    const int nsub = int((nk + kSub - 1) / kSub);
    const int64_t sb0 = j0 / kSub;
    for (int u = 0; u < nsub; ++u) {
      scores_sub(qb, L.dpad, kp + size_t(sb0 + u) * 2 * size_t(L.ndc) * kTileWords, L.ndc,
                 s + u * kSub);
    }
    for (int i = 0; i < kQ; ++i) {
      int64_t lo = 0, hi = nk;
      if (windowed && i < nq) {
        lo = a.kv_begin[i0 + i] - j0;
        hi = imin(nk, a.kv_end[i0 + i] - j0);
      }
      softmax_row(s + i * kBlock, nsub * kSub, lo, hi, a.scale, st, i, pb + i * kBlock);
    }
    const uint32_t* vt = vp + size_t(sb0) * size_t(L.ncc) * kTileWords;
    for (int cc = 0; cc < L.ncc; cc += 2) {
      const int pair = imin(2, L.ncc - cc);
      values_cols(pb, vt + size_t(cc) * kTileWords, L.ncc, nsub, pair, ob + cc * 16, L.hd);
    }
    for (int i = 0; i < kQ; ++i) {
      const __m512 al = _mm512_set1_ps(st.alpha[i]);
      for (int c = 0; c < L.hd; c += 16) {
        float* d = o + i * L.hd + c;
        _mm512_storeu_ps(d, _mm512_fmadd_ps(_mm512_loadu_ps(d), al,
                                            _mm512_loadu_ps(ob + i * L.hd + c)));
      }
    }
  }
  amx::release_tiles();

  for (int64_t i = 0; i < nq; ++i) {
    const __m512 inv = _mm512_set1_ps(1.0f / st.l[i]);
    for (int c = 0; c < L.hd; c += 16) {
      _mm512_storeu_ps(out + i * a.ld_o + c, _mm512_mul_ps(_mm512_loadu_ps(o + i * L.hd + c), inv));
    }
  }
}

}  // namespace

bool attn_flash_amx_available() {
  return cpu_features().amx_bf16 && amx_tiles_permitted();
}

void attn_flash_amx_bf16(const AttentionArgs& a, ThreadPool* pool) {
  const Layout L(a);
  const int n_threads = pool ? imax(1, pool->n_threads()) : 1;
  ScopedArray<FlashScratch> scratch(static_cast<size_t>(n_threads));
  auto pack = [&](int64_t b, int h, int64_t j0, int64_t j1, uint32_t* kd, uint32_t* vd) {
    pack_k(a.k + b * a.batch_k + int64_t(h) * L.hd, a.ld_k, j0, j1, a.n_kv, L, kd);
    pack_v(a.v + b * a.batch_v + int64_t(h) * L.hd, a.ld_v, j0, j1, a.n_kv, L, vd);
  };
  auto tile = [&](int64_t b, int h, int64_t i0, int64_t nq, const uint32_t* kp,
                  const uint32_t* vp, int thread) {
    amx_tile(a, L, b, h, i0, nq, kp, vp, scratch[size_t(thread)]);
  };
  flash_schedule<uint32_t>(a, kQ, L.nsb * kSub, L.kw, L.vw, pool, pack, tile);
}

}  // namespace kern
}  // namespace ffvo
