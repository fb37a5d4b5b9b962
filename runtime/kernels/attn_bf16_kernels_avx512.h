// Internal: the BF16 flash-attention policy on vdpbf16ps (AVX512-BF16) for the driver
// (attn_flash_driver.h), over the vector operations and block shape of Ops (Avx512Ops: the
// BF16 precision's kernel; Avx512F32Ops: 64-key blocks and the lazy softmax, the value pass of
// the INT8 precision at the Bf16 level). Include only from *_bf16.cpp files.
//   scores: qt holds (q[i][2p], q[i][2p+1]) pairs as qt[p][i] (32-bit words), a key's pair is
//           broadcast: S^T[j][i] += k[j][2p] q[i][2p] + k[j][2p+1] q[i][2p+1];
//   values: P^T and v are paired along keys: pb[j/2][i] = (p[j][i], p[j+1][i]),
//           vb[j/2][c] = (v[j][c], v[j+1][c]); O^T[c][i] += pair dot.
// k and v are converted once per head by the driver's packing step (k rows of bf16 pairs,
// v pairs along keys); only P is converted per block. Softmax and accumulation stay f32.
#pragma once
#include "vmath_avx512.h"

#include "attn_flash_driver.h"
#include "attn_ops_avx512.h"
#include "bf16_pack_avx512.h"

namespace ffvo {
namespace kern {
namespace {

inline __m512bh as_bh(__m512i x) { return (__m512bh)x; }

inline __m512i bcast32(const uint32_t* p) {
  return _mm512_set1_epi32(int(*p));
}

template <class Ops>
struct Bf16KernelsT : Ops {
  using Ops::W;
  using Ops::kRK;
  using Ops::kRC;
  using Ops::kBlockKeys;
  using KvWord = uint32_t;  // one bf16 pair

  // Packed K: [n_kv][hd/2] pairs (k[j][2p], k[j][2p+1]); packed V: [ceil(n_kv/2)][hd] pairs
  // (v[2j'][c], v[2j'+1][c]), the missing partner of an odd last key being zero.
  static size_t k_words(int64_t n_kv, int hd) { return size_t(n_kv) * size_t(hd / 2); }
  static size_t v_words(int64_t n_kv, int hd) { return size_t((n_kv + 1) / 2) * size_t(hd); }
  static void pack_k(const AttentionArgs& a, int64_t b, int h, int64_t j0, int64_t j1, bool,
                     uint32_t* dst) {
    const float* k = head_k(a, b, h);
    const int64_t ld = a.ld_k;
    const int hd = a.head_dim;
    for (int64_t j = j0; j < j1; ++j) {
      for (int c = 0; c < hd; c += 16) {
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + j * (hd / 2) + c / 2),
                            (__m256i)_mm512_cvtneps_pbh(_mm512_loadu_ps(k + j * ld + c)));
      }
    }
  }
  // j0 is even (the driver packs in chunks of an even number of rows).
  static void pack_v(const AttentionArgs& a, int64_t b, int h, int64_t j0, int64_t j1, bool,
                     uint32_t* dst) {
    const float* v = head_v(a, b, h);
    const int64_t ld = a.ld_v, n_kv = a.n_kv;
    const int hd = a.head_dim;
    for (int64_t j = j0; j < j1; j += 2) {
      const bool alone = j + 1 >= n_kv;
      for (int c = 0; c < hd; c += 16) {
        const __m512 even = _mm512_loadu_ps(v + j * ld + c);
        const __m512 odd = alone ? _mm512_setzero_ps() : _mm512_loadu_ps(v + (j + 1) * ld + c);
        _mm512_storeu_si512(dst + (j / 2) * hd + c, pair_bf16(even, odd));
      }
    }
  }

  template <int QV>
  static void pack_q(const AttentionArgs& a, int64_t b, int h, int64_t i0, int64_t nq, bool,
                     FlashScratch& sc) {
    constexpr int QT = QV * W;
    const int hd = a.head_dim;
    const int64_t ldq = a.ld_q;
    const float* q = head_q(a, b, h) + i0 * ldq;
    uint32_t* qt = sc.qt.get<uint32_t>(size_t(hd / 2) * QT);
    alignas(64) uint32_t row[64];  // hd <= 128: 64 pairs
    for (int64_t i = 0; i < QT; ++i) {
      if (i < nq) {
        for (int c = 0; c < hd; c += 16) {
          _mm256_store_si256(reinterpret_cast<__m256i*>(row + c / 2),
                             (__m256i)_mm512_cvtneps_pbh(_mm512_loadu_ps(q + i * ldq + c)));
        }
      } else {
        memset(row, 0, sizeof(row));
      }
      for (int p = 0; p < hd / 2; ++p) qt[p * QT + i] = row[p];
    }
  }

  template <int QV, int R>
  static void qk_micro(const uint32_t* qt, const uint32_t* kb, int hd, float* s) {
    constexpr int QT = QV * W;
    __m512 acc[R][QV];
    for (int r = 0; r < R; ++r)
      for (int v = 0; v < QV; ++v) acc[r][v] = _mm512_setzero_ps();
    const int half = hd / 2;
    for (int p = 0; p < half; ++p) {
      __m512i qv[QV];
      for (int v = 0; v < QV; ++v) qv[v] = _mm512_loadu_si512(qt + p * QT + v * W);
      for (int r = 0; r < R; ++r) {
        const __m512i kv = bcast32(kb + r * half + p);
        for (int v = 0; v < QV; ++v) acc[r][v] = _mm512_dpbf16_ps(acc[r][v], as_bh(kv), as_bh(qv[v]));
      }
    }
    for (int r = 0; r < R; ++r)
      for (int v = 0; v < QV; ++v) _mm512_storeu_ps(s + r * QT + v * W, acc[r][v]);
  }

  template <int QV>
  static void qk(const uint32_t* kpack, int64_t j0, int nk, int hd, FlashScratch& sc, float* s) {
    constexpr int QT = QV * W;
    const int half = hd / 2;
    const uint32_t* kb = kpack + j0 * half;
    const uint32_t* qt = static_cast<const uint32_t*>(sc.qt.p);
    int j = 0;
    for (; j + kRK <= nk; j += kRK) qk_micro<QV, kRK>(qt, kb + j * half, hd, s + j * QT);
    for (; j < nk; ++j) qk_micro<QV, 1>(qt, kb + j * half, hd, s + j * QT);
  }

  template <int QV, int R>
  static void pv_micro(const uint32_t* vb, int hd, int nk2, const uint32_t* pb, float* ot) {
    constexpr int QT = QV * W;
    __m512 acc[R][QV];
    for (int r = 0; r < R; ++r)
      for (int u = 0; u < QV; ++u) acc[r][u] = _mm512_setzero_ps();  // block sum, see driver
    for (int j = 0; j < nk2; ++j) {
      __m512i pv[QV];
      for (int u = 0; u < QV; ++u) pv[u] = _mm512_loadu_si512(pb + j * QT + u * W);
      for (int r = 0; r < R; ++r) {
        const __m512i vv = bcast32(vb + j * hd + r);
        for (int u = 0; u < QV; ++u) acc[r][u] = _mm512_dpbf16_ps(acc[r][u], as_bh(vv), as_bh(pv[u]));
      }
    }
    for (int r = 0; r < R; ++r)
      for (int u = 0; u < QV; ++u) {
        float* d = ot + r * QT + u * W;
        _mm512_storeu_ps(d, _mm512_add_ps(_mm512_loadu_ps(d), acc[r][u]));
      }
  }

  template <int QV>
  static void pv(const uint32_t* vpack, int64_t j0, int nk, int hd, const float* p,
                 FlashScratch& sc, float* ot) {
    constexpr int QT = QV * W;
    const int nk2 = (nk + 1) / 2;
    const uint32_t* vb = vpack + (j0 / 2) * hd;  // j0 is even
    uint32_t* pb = sc.pb.get<uint32_t>(size_t(kBlockKeys / 2 + 1) * QT);
    for (int j2 = 0; j2 < nk2; ++j2) {
      const int j = 2 * j2;
      const bool odd_tail = j + 1 >= nk;  // the last key of an odd block pairs with p = 0
      for (int u = 0; u < QV; ++u) {
        const __m512 a = _mm512_loadu_ps(p + j * QT + u * W);
        const __m512 b = odd_tail ? _mm512_setzero_ps() : _mm512_loadu_ps(p + (j + 1) * QT + u * W);
        _mm512_storeu_si512(pb + j2 * QT + u * W, pair_bf16(a, b));
      }
    }
    int c = 0;
    for (; c + kRC <= hd; c += kRC) pv_micro<QV, kRC>(vb + c, hd, nk2, pb, ot + c * QT);
    for (; c + 2 <= hd; c += 2) pv_micro<QV, 2>(vb + c, hd, nk2, pb, ot + c * QT);
    for (; c < hd; ++c) pv_micro<QV, 1>(vb + c, hd, nk2, pb, ot + c * QT);
  }
};

}  // namespace
}  // namespace kern
}  // namespace ffvo
