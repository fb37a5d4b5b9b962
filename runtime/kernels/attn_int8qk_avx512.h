// Internal: the INT8 precision's score pass on vpdpbusd (AVX512-VNNI) as a policy over Base,
// whose softmax and value pass it keeps (attn_flash_int8_vnni.cpp: the f32 kernel's;
// attn_flash_int8_bf16.cpp: the bf16 kernel's). Include only from *_vnni.cpp / *_bf16.cpp.
//   q tile:  qt[p][i] = the 4 bytes q_q[i][4p .. 4p+3] + 128 (u8: vpdpbusd's unsigned operand);
//   k rows:  [k_q[j][0 .. hd) as hd/4 words][s_k[j]][-128 * sum_c k_q[j][c]] (the +128 undone);
//   S^T[j][i] = (sum_p dpbusd(qt[p][i], k[j][p]) - 128 sum_c k_q[j][c]) * s_q[i] * s_k[j].
// The integer sum is exact (|sum| <= 128 * 255 * 127 < 2^31), so scores differ from the
// dequantized f32 emulation only by the two scale roundings.
#pragma once
#include "vmath_avx512.h"

#include "attn_flash_driver.h"
#include "attn_kernels.h"

namespace ffvo {
namespace kern {
namespace {

// acc += u8 a . s8 b by 4-byte groups. Inline asm because GCC 12's register allocation of the
// intrinsic's tied accumulator copied each of the 24 accumulators through another register and
// the stack on every step (perf annotate: more movs than vpdpbusd; slower than bf16 overall).
inline __m512i dpbusd(__m512i acc, __m512i a, __m512i b) {
  asm("vpdpbusd %[b], %[a], %[acc]" : [acc] "+v"(acc) : [a] "v"(a), [b] "v"(b));
  return acc;
}

struct Int8Args : AttentionArgs {
  Int8QkView qk;
};

template <class Base>
struct Int8QkT : Base {
  using Word = typename Base::KvWord;  // 4 bytes: K rows are stored as 32-bit words
  static_assert(sizeof(Word) == 4, "K rows of 32-bit words");
  using Base::W;
  using Base::kRK;
  // Packed K rows of hd/4 + 2 words (above); V is Base's.
  static int k_row_words(int hd) { return hd / 4 + 2; }
  static size_t k_words(int64_t n_kv, int hd) { return size_t(n_kv) * size_t(k_row_words(hd)); }

  static void pack_k(const AttentionArgs& a, int64_t b, int h, int64_t j0, int64_t j1, bool,
                     Word* dst) {
    const Int8QkView& qk = static_cast<const Int8Args&>(a).qk;
    const int hd = a.head_dim, rw = k_row_words(hd);
    const size_t head = size_t(b) * size_t(qk.heads) + size_t(h);
    for (int64_t j = j0; j < j1; ++j) {
      const size_t r = head * size_t(qk.n_kv) + size_t(j);
      const int8_t* src = qk.k + r * size_t(hd);
      Word* d = dst + j * rw;
      memcpy(d, src, size_t(hd));
      int32_t sum = 0;
      for (int c = 0; c < hd; ++c) sum += src[c];
      const int32_t corr = -128 * sum;
      memcpy(d + hd / 4, &qk.k_scale[r], sizeof(float));
      memcpy(d + hd / 4 + 1, &corr, sizeof(corr));
    }
  }

  // qt: [hd/4][QT] words of 4 u8; the tile's query scales (0 for padding rows) follow it.
  template <int QV>
  static void pack_q(const AttentionArgs& a, int64_t b, int h, int64_t i0, int64_t nq, bool,
                     FlashScratch& sc) {
    constexpr int QT = QV * W;
    const Int8QkView& qk = static_cast<const Int8Args&>(a).qk;
    const int hd = a.head_dim, np = hd / 4;
    uint32_t* qt = sc.qt.get<uint32_t>(size_t(np) * QT + QT);
    float* qs = reinterpret_cast<float*>(qt + size_t(np) * QT);
    const size_t head = size_t(b) * size_t(qk.heads) + size_t(h);
    for (int64_t i = 0; i < QT; ++i) {
      if (i < nq) {
        const size_t r = head * size_t(qk.n_q) + size_t(i0 + i);
        const uint8_t* src = reinterpret_cast<const uint8_t*>(qk.q + r * size_t(hd));
        for (int p = 0; p < np; ++p) {
          uint32_t w;
          memcpy(&w, src + 4 * p, 4);
          qt[p * QT + i] = w ^ 0x80808080u;  // + 128 per byte: s8 -> u8
        }
        qs[i] = qk.q_scale[r];
      } else {
        for (int p = 0; p < np; ++p) qt[p * QT + i] = 0x80808080u;  // q = 0
        qs[i] = 0.0f;
      }
    }
  }

  template <int QV, int R>
  static void qk_micro(const uint32_t* qt, const float* qs, const uint32_t* kw, int hd, float* s) {
    constexpr int QT = QV * W;
    const int np = hd / 4, rw = k_row_words(hd);
    __m512i acc[R][QV];
    for (int r = 0; r < R; ++r)
      for (int v = 0; v < QV; ++v) acc[r][v] = _mm512_setzero_si512();
    for (int p = 0; p < np; ++p) {
      __m512i qv[QV];
      for (int v = 0; v < QV; ++v) qv[v] = _mm512_loadu_si512(qt + p * QT + v * W);
      for (int r = 0; r < R; ++r) {
        const __m512i kb = _mm512_set1_epi32(int(kw[r * rw + p]));
        for (int v = 0; v < QV; ++v) acc[r][v] = dpbusd(acc[r][v], qv[v], kb);
      }
    }
    for (int r = 0; r < R; ++r) {
      const __m512i corr = _mm512_set1_epi32(int(kw[r * rw + np + 1]));
      const __m512 ks = _mm512_castsi512_ps(_mm512_set1_epi32(int(kw[r * rw + np])));
      for (int v = 0; v < QV; ++v) {
        const __m512 d = _mm512_cvtepi32_ps(_mm512_add_epi32(acc[r][v], corr));
        _mm512_storeu_ps(s + r * QT + v * W,
                         _mm512_mul_ps(_mm512_mul_ps(d, _mm512_loadu_ps(qs + v * W)), ks));
      }
    }
  }

  template <int QV>
  static void qk(const Word* kpack, int64_t j0, int nk, int hd, FlashScratch& sc, float* s) {
    constexpr int QT = QV * W, RK = kRK;
    const int rw = k_row_words(hd);
    const uint32_t* qt = static_cast<const uint32_t*>(sc.qt.p);
    const float* qs = reinterpret_cast<const float*>(qt + size_t(hd / 4) * QT);
    const uint32_t* k = reinterpret_cast<const uint32_t*>(kpack) + j0 * rw;
    int j = 0;
    for (; j + RK <= nk; j += RK) qk_micro<QV, RK>(qt, qs, k + j * rw, hd, s + j * QT);
    for (; j < nk; ++j) qk_micro<QV, 1>(qt, qs, k + j * rw, hd, s + j * QT);
  }
};

// The call's arguments with its int8 q and k attached, run on Int8QkT<Base>.
template <class Base>
void run_int8qk(const AttentionArgs& a, const Int8QkView& qk, ThreadPool* pool) {
  Int8Args args;
  static_cast<AttentionArgs&>(args) = a;
  args.qk = qk;
  flash_run<Int8QkT<Base>>(args, false, pool);
}

}  // namespace
}  // namespace kern
}  // namespace ffvo
