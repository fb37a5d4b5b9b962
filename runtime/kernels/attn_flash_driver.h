// Internal: the flash-attention algorithm, written once over a "policy" that supplies the SIMD
// vector operations and the two register-blocked microkernels. Each ISA file includes this
// header and instantiates it with its own policy; everything here has internal linkage, so the
// per-ISA copies (compiled with different flags) never meet at link time.
//
// Work unit: one query tile (QT = QV x W rows) of one head of one batch. The tile's queries are
// packed transposed, qt[c][i], so that the score microkernel computes S^T = K . Q^T with a
// broadcast of one key element against QV vectors of queries: K and V are read in place from
// their strided rows (no repacking in f32), and the softmax statistics of the QT queries are
// plain vectors (max and sum over keys are element-wise over S^T rows; no horizontal ops).
//   S^T[j][i] = sum_c k[j][c] qt[c][i]                       (qk microkernel, RK keys x QV vecs)
//   m' = max(m, max_j S^T[j]), alpha = e^{scale (m - m')},  P^T = e^{scale (S^T - m')}
//   l = alpha l + sum_j P^T[j],  O^T = alpha O^T + sum_j v[j][c] P^T[j][i]
//                                                            (pv microkernel, RC dims x QV vecs)
// Finally o[i][c] = O^T[c][i] / l[i]. Rows fully masked so far keep m = -FLT_MAX (not -inf),
// so no inf - inf appears; their p are exactly 0.
//
// K and V of a (batch, head) are first packed into contiguous rows (f32, or bf16 words for the
// bf16 policy), in parallel, and then all query tiles of that head read the packed copy. In the
// model's layout (q/k/v slices of a qkv row of 3072 floats) each key row sits on its own 4 KiB
// page; reading 8k such rows for every query tile thrashed the TLB, and the bf16 kernel would
// otherwise convert every key block once per query tile.
#pragma once
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include <type_traits>

#include "ffvo/runtime/attention.h"
#include "ffvo/runtime/half.h"
#include "ffvo/runtime/thread_pool.h"
#include "isa_local.h"

namespace ffvo {
namespace kern {
namespace {

using isa_local::AlignedBuf;
using isa_local::imax;
using isa_local::imin;
using isa_local::ScopedArray;

struct FlashScratch {
  AlignedBuf qt, s, ot, pb;
};

inline float round_bf16(float x) { return bf16_to_f32(f32_to_bf16(x)); }

// Row 0 of head h of batch b in q, k and v.
inline const float* head_q(const AttentionArgs& a, int64_t b, int h) {
  return a.q + b * a.batch_q + int64_t(h) * a.head_dim;
}
inline const float* head_k(const AttentionArgs& a, int64_t b, int h) {
  return a.k + b * a.batch_k + int64_t(h) * a.head_dim;
}
inline const float* head_v(const AttentionArgs& a, int64_t b, int h) {
  return a.v + b * a.batch_v + int64_t(h) * a.head_dim;
}

// The keys [kv0, kv1) that queries i0 .. i0 + nq - 1 see: all, or the union of their windows
// with kv0 rounded down to a multiple of `align`. Returns whether the call has windows.
inline bool tile_key_range(const AttentionArgs& a, int64_t i0, int64_t nq, int64_t align,
                           int64_t* kv0, int64_t* kv1) {
  *kv0 = 0;
  *kv1 = a.n_kv;
  if (!a.kv_begin) return false;
  *kv0 = a.n_kv;
  *kv1 = 0;
  for (int64_t i = 0; i < nq; ++i) {
    *kv0 = imin(*kv0, a.kv_begin[i0 + i]);
    *kv1 = imax(*kv1, a.kv_end[i0 + i]);
  }
  *kv0 -= *kv0 % align;
  return true;
}

// Policies opt into the lazy softmax below with `static constexpr bool kLazySoftmax = true` and
// two more operations: exp2(x) for x <= kLazyHeadroom + 1 (x below -126 may give any value in
// [0, 2^-125]: such a p is absorbed by the l >= 1 it is added to), exp2z(x) (exactly 0 for
// x = -inf, for windowed blocks), and any_gt(a, b) (some lane a > b).
template <class P, class = void>
struct LazySoftmax : std::false_type {};
template <class P>
struct LazySoftmax<P, std::void_t<decltype(P::kLazySoftmax)>>
    : std::integral_constant<bool, P::kLazySoftmax> {};

// The running max m may lag the true max by up to 8 (log2 units): p = 2^(c s - c m) <= 256, so
// O and l are rescaled only when some query's max grows by more than that (a few times per
// row instead of once per key block), and exp is a base-2 polynomial (FlashAttention-4's
// trick). The result o = O / l is the same function; only roundings differ.
constexpr float kLazyHeadroom = 8.0f;

template <class P, int QV>
void lazy_softmax_block(float scale, bool windowed, int nk, float* s, typename P::V* vm,
                        typename P::V* vl, float* ot, int hd) {
  using V = typename P::V;
  constexpr int W = P::W, QT = QV * W;
  const V vc = P::set1(scale * 1.44269504088896341f);  // scores to log2 units
  V bm[QV], lsum[QV], nsm[QV];
  for (int v = 0; v < QV; ++v) bm[v] = vm[v];
  for (int j = 0; j < nk; ++j) {
    for (int v = 0; v < QV; ++v) bm[v] = P::max(bm[v], P::load(s + j * QT + v * W));
  }
  bool grow = false;  // some lane's max grew by more than the headroom: rescale now
  const V head = P::set1(kLazyHeadroom);
  for (int v = 0; v < QV; ++v) grow |= P::any_gt(P::mul(P::sub(bm[v], vm[v]), vc), head);
  if (grow) {
    V alpha[QV];
    for (int v = 0; v < QV; ++v) {
      alpha[v] = P::exp2z(P::mul(P::sub(vm[v], bm[v]), vc));
      vm[v] = bm[v];
      vl[v] = P::mul(vl[v], alpha[v]);
    }
    for (int c = 0; c < hd; ++c) {
      for (int v = 0; v < QV; ++v) {
        P::store(ot + c * QT + v * W, P::mul(P::load(ot + c * QT + v * W), alpha[v]));
      }
    }
  }
  for (int v = 0; v < QV; ++v) {
    // -m c, capped so that a row still fully masked (m = -FLT_MAX) gives -inf + FLT_MAX = -inf.
    nsm[v] = P::min(P::mul(P::sub(P::zero(), vm[v]), vc), P::set1(FLT_MAX));
    lsum[v] = P::zero();
  }
  if (windowed) {
    for (int j = 0; j < nk; ++j) {
      for (int v = 0; v < QV; ++v) {
        const V p = P::exp2z(P::fmadd(P::load(s + j * QT + v * W), vc, nsm[v]));
        lsum[v] = P::add(lsum[v], p);
        P::store(s + j * QT + v * W, p);
      }
    }
  } else {
    for (int j = 0; j < nk; ++j) {
      for (int v = 0; v < QV; ++v) {
        const V p = P::exp2(P::fmadd(P::load(s + j * QT + v * W), vc, nsm[v]));
        lsum[v] = P::add(lsum[v], p);
        P::store(s + j * QT + v * W, p);
      }
    }
  }
  for (int v = 0; v < QV; ++v) vl[v] = P::add(vl[v], lsum[v]);
}

template <class P, int QV>
void flash_tile(const AttentionArgs& a, bool emulate_bf16, int64_t b, int h, int64_t i0,
                int64_t nq, const typename P::KvWord* kpack, const typename P::KvWord* vpack,
                FlashScratch& sc) {
  using V = typename P::V;
  constexpr int W = P::W, QT = QV * W, KB = P::kBlockKeys;
  const int hd = a.head_dim;
  float* o = a.o + b * a.batch_o + i0 * a.ld_o + int64_t(h) * hd;

  P::template pack_q<QV>(a, b, h, i0, nq, emulate_bf16, sc);

  int64_t kv0, kv1;  // blocks start on an even key: the bf16 value pairs are (2j, 2j+1)
  const bool windowed = tile_key_range(a, i0, nq, 2, &kv0, &kv1);
  float* s = sc.s.get<float>(size_t(KB) * QT);
  float* ot = sc.ot.get<float>(size_t(hd) * QT);
  memset(ot, 0, sizeof(float) * size_t(hd) * QT);
  V vm[QV], vl[QV];
  for (int v = 0; v < QV; ++v) {
    vm[v] = P::set1(-FLT_MAX);
    vl[v] = P::zero();
  }
  const V vscale = P::set1(a.scale);

  for (int64_t j0 = kv0; j0 < kv1; j0 += KB) {
    const int nk = int(imin<int64_t>(KB, kv1 - j0));
    P::template qk<QV>(kpack, j0, nk, hd, sc, s);

    if (windowed) {  // -inf outside each query's own window
      for (int64_t i = 0; i < nq; ++i) {
        const int64_t lo = a.kv_begin[i0 + i] - j0, hi = a.kv_end[i0 + i] - j0;
        if (lo <= 0 && hi >= nk) continue;
        for (int j = 0; j < nk; ++j) {
          if (j < lo || j >= hi) s[size_t(j) * QT + size_t(i)] = -INFINITY;
        }
      }
    }
    if constexpr (LazySoftmax<P>::value) {
      lazy_softmax_block<P, QV>(a.scale, windowed, nk, s, vm, vl, ot, hd);
    } else {
      V bm[QV], lsum[QV], nsm[QV], alpha[QV];
      for (int v = 0; v < QV; ++v) bm[v] = vm[v];
      for (int j = 0; j < nk; ++j) {
        for (int v = 0; v < QV; ++v) bm[v] = P::max(bm[v], P::load(s + j * QT + v * W));
      }
      for (int v = 0; v < QV; ++v) {
        alpha[v] = P::exp(P::mul(P::sub(vm[v], bm[v]), vscale));
        vm[v] = bm[v];
        // -m' scale, capped so that a row still fully masked (m' = -FLT_MAX) with scale > 1
        // gives -inf + FLT_MAX = -inf (p = 0), never -inf + inf.
        nsm[v] = P::min(P::mul(P::sub(P::zero(), bm[v]), vscale), P::set1(FLT_MAX));
        lsum[v] = P::zero();
      }
      for (int j = 0; j < nk; ++j) {
        for (int v = 0; v < QV; ++v) {
          const V p = P::exp(P::fmadd(P::load(s + j * QT + v * W), vscale, nsm[v]));
          lsum[v] = P::add(lsum[v], p);
          P::store(s + j * QT + v * W, p);
        }
      }
      for (int v = 0; v < QV; ++v) vl[v] = P::fmadd(vl[v], alpha[v], lsum[v]);
      for (int c = 0; c < hd; ++c) {
        for (int v = 0; v < QV; ++v) {
          P::store(ot + c * QT + v * W, P::mul(P::load(ot + c * QT + v * W), alpha[v]));
        }
      }
    }
    if (emulate_bf16) {
      for (int j = 0; j < nk; ++j) {
        for (int i = 0; i < QT; ++i) s[j * QT + i] = round_bf16(s[j * QT + i]);
      }
    }
    P::template pv<QV>(vpack, j0, nk, hd, s, sc, ot);
  }

  alignas(64) float inv[QT];
  for (int v = 0; v < QV; ++v) P::store(inv + v * W, P::div(P::set1(1.0f), vl[v]));
  for (int64_t i = 0; i < nq; ++i) {
    float* orow = o + i * a.ld_o;
    for (int c = 0; c < hd; ++c) orow[c] = ot[c * QT + i] * inv[i];
  }
}

// Policies with the lazy softmax may also run kMultiTiles query tiles per task: the tiles walk
// the key blocks in step, so each K and V block is read from memory once for all of them and
// from L2 after that. At the pi3 global shape (49,440 keys) the packed K and V of a head are
// 25 MB, and one tile per pass streamed them from L3 for every 24 queries.
template <class P, class = void>
struct MultiTiles : std::integral_constant<int, 1> {};
template <class P>
struct MultiTiles<P, std::void_t<decltype(P::kMultiTiles)>>
    : std::integral_constant<int, P::kMultiTiles> {};

// nsub full tiles of QT = QV * W queries from row i0, without windows; sc[0 .. nsub) their
// scratch. The arithmetic of every tile is exactly flash_tile's.
template <class P, int QV>
void flash_multi_tile(const AttentionArgs& a, bool emulate_bf16, int64_t b, int h, int64_t i0,
                      int nsub, const typename P::KvWord* kpack, const typename P::KvWord* vpack,
                      FlashScratch* sc) {
  using V = typename P::V;
  constexpr int W = P::W, QT = QV * W, KB = P::kBlockKeys, NT = MultiTiles<P>::value;
  const int hd = a.head_dim;
  V vm[NT][QV], vl[NT][QV];
  float* s[NT];
  float* ot[NT];
  for (int t = 0; t < nsub; ++t) {
    P::template pack_q<QV>(a, b, h, i0 + int64_t(t) * QT, QT, emulate_bf16, sc[t]);
    s[t] = sc[t].s.get<float>(size_t(KB) * QT);
    ot[t] = sc[t].ot.get<float>(size_t(hd) * QT);
    memset(ot[t], 0, sizeof(float) * size_t(hd) * QT);
    for (int v = 0; v < QV; ++v) {
      vm[t][v] = P::set1(-FLT_MAX);
      vl[t][v] = P::zero();
    }
  }
  for (int64_t j0 = 0; j0 < a.n_kv; j0 += KB) {
    const int nk = int(imin<int64_t>(KB, a.n_kv - j0));
    for (int t = 0; t < nsub; ++t) {
      P::template qk<QV>(kpack, j0, nk, hd, sc[t], s[t]);
      lazy_softmax_block<P, QV>(a.scale, false, nk, s[t], vm[t], vl[t], ot[t], hd);
      if (emulate_bf16) {
        for (int j = 0; j < nk; ++j) {
          for (int i = 0; i < QT; ++i) s[t][j * QT + i] = round_bf16(s[t][j * QT + i]);
        }
      }
      P::template pv<QV>(vpack, j0, nk, hd, s[t], sc[t], ot[t]);
    }
  }
  for (int t = 0; t < nsub; ++t) {
    float* o = a.o + b * a.batch_o + (i0 + int64_t(t) * QT) * a.ld_o + int64_t(h) * hd;
    alignas(64) float inv[QT];
    for (int v = 0; v < QV; ++v) P::store(inv + v * W, P::div(P::set1(1.0f), vl[t][v]));
    for (int64_t i = 0; i < QT; ++i) {
      float* orow = o + i * a.ld_o;
      for (int c = 0; c < hd; ++c) orow[c] = ot[t][c * QT + i] * inv[i];
    }
  }
}

// Runs all (batch x head x query tile) tasks of one call: heads are taken in groups (enough
// query tiles per group to keep every thread busy); a group's K and V are packed in parallel,
// then its tiles run in parallel. The grouping depends only on the shape, and every tile is
// computed the same way whichever thread takes it.
//   pack(b, h, j0, j1, k_dst, v_dst): pack key rows [j0, j1) of [0, pack_rows) into the head's
//       kw words of K and vw words of V (j0 a multiple of kPackRows; pack_rows may exceed
//       n_kv where a layout pads the keys);
//   tile(b, h, i0, nq, k_src, v_src, thread): one query tile of at most qt_max rows.
template <class Word, class PackFn, class TileFn>
void flash_schedule(const AttentionArgs& a, int64_t qt_max, int64_t pack_rows, size_t kw,
                    size_t vw, ThreadPool* pool, PackFn pack, TileFn tile) {
  constexpr int64_t kPackRows = 256;  // rows per packing task (even, a multiple of 32)
  const int64_t tiles = (a.n_q + qt_max - 1) / qt_max;
  const int64_t n_bh = a.batch * a.heads;
  // At least 32 tiles per group, and packed copies of at most ~256 MiB.
  const size_t bh_bytes = (kw + vw) * sizeof(Word);
  int64_t group = imax<int64_t>(1, (32 + tiles - 1) / tiles);
  group = imin<int64_t>(group, imax<int64_t>(1, int64_t((size_t(256) << 20) / imax<size_t>(bh_bytes, 1))));
  group = imin(group, n_bh);
  AlignedBuf packed;
  Word* pk = packed.get<Word>(size_t(group) * (kw + vw));
  const int64_t pack_chunks = (pack_rows + kPackRows - 1) / kPackRows;

  for (int64_t g0 = 0; g0 < n_bh; g0 += group) {
    const int64_t gn = imin(group, n_bh - g0);
    parallel_for(pool, gn * pack_chunks, [&](int64_t t, int) {
      const int64_t bh = g0 + t / pack_chunks, c = t % pack_chunks;
      const int64_t j0 = c * kPackRows, j1 = imin(pack_rows, j0 + kPackRows);
      Word* kp = pk + size_t(bh - g0) * (kw + vw);
      pack(bh / a.heads, int(bh % a.heads), j0, j1, kp, kp + kw);
    });
    parallel_for(pool, gn * tiles, [&](int64_t t, int thread) {
      const int64_t bh = g0 + t / tiles, i0 = (t % tiles) * qt_max;
      const Word* kp = pk + size_t(bh - g0) * (kw + vw);
      tile(bh / a.heads, int(bh % a.heads), i0, imin<int64_t>(qt_max, a.n_q - i0), kp,
           kp + kw, thread);
    });
  }
}

// flash_tile over the policy P's tiles of up to kMaxQV vectors of queries.
template <class P>
void flash_run(const AttentionArgs& a, bool emulate_bf16, ThreadPool* pool) {
  using Word = typename P::KvWord;
  constexpr int QTmax = P::kMaxQV * P::W;
  const int hd = a.head_dim;
  const int n_threads = pool ? imax(1, pool->n_threads()) : 1;
  // Several tiles per task where the policy has them and no query has a window.
  const int nt = a.kv_begin ? 1 : MultiTiles<P>::value;
  ScopedArray<FlashScratch> scratch(static_cast<size_t>(n_threads) * size_t(nt));
  auto pack = [&](int64_t b, int h, int64_t j0, int64_t j1, Word* kp, Word* vp) {
    P::pack_k(a, b, h, j0, j1, emulate_bf16, kp);
    P::pack_v(a, b, h, j0, j1, emulate_bf16, vp);
  };
  auto tile = [&](int64_t b, int h, int64_t i0, int64_t nq, const Word* kp, const Word* vp,
                  int thread) {
    FlashScratch* sc = &scratch[size_t(thread) * size_t(nt)];
    if constexpr (MultiTiles<P>::value > 1) {
      const int nfull = int(nq / QTmax);
      if (nt > 1 && nfull > 1) {
        flash_multi_tile<P, P::kMaxQV>(a, emulate_bf16, b, h, i0, nfull, kp, vp, sc);
        i0 += int64_t(nfull) * QTmax;
        nq -= int64_t(nfull) * QTmax;
        if (nq == 0) return;
      }
    }
    while (nq > 0) {  // one tile at a time (all of them where nt == 1)
      const int64_t n = imin<int64_t>(nq, QTmax);
      switch (int((n + P::W - 1) / P::W)) {
        case 1: flash_tile<P, 1>(a, emulate_bf16, b, h, i0, n, kp, vp, *sc); break;
        case 2:
          if constexpr (P::kMaxQV >= 2) flash_tile<P, 2>(a, emulate_bf16, b, h, i0, n, kp, vp, *sc);
          break;
        case 3:
          if constexpr (P::kMaxQV >= 3) flash_tile<P, 3>(a, emulate_bf16, b, h, i0, n, kp, vp, *sc);
          break;
        default:
          if constexpr (P::kMaxQV >= 4) flash_tile<P, 4>(a, emulate_bf16, b, h, i0, n, kp, vp, *sc);
          break;
      }
      i0 += n;
      nq -= n;
    }
  };
  flash_schedule<Word>(a, int64_t(nt) * QTmax, a.n_kv, P::k_words(a.n_kv, hd),
                       P::v_words(a.n_kv, hd), pool, pack, tile);
}

// The f32 microkernels, generic over the vector operations of P (used by the generic, avx2 and
// avx512 policies through F32Kernels<Ops>).
template <class Ops>
struct F32Kernels : Ops {
  using V = typename Ops::V;
  using KvWord = float;
  static constexpr int W = Ops::W;

  // Packed K and V: [n_kv][hd] f32 rows (rounded to bf16 values when emulating bf16).
  static size_t k_words(int64_t n_kv, int hd) { return size_t(n_kv) * size_t(hd); }
  static size_t v_words(int64_t n_kv, int hd) { return size_t(n_kv) * size_t(hd); }
  static void pack_rows(const float* x, int64_t ld, int64_t j0, int64_t j1, int hd, bool round,
                        float* dst) {
    for (int64_t j = j0; j < j1; ++j) {
      const float* src = x + j * ld;
      float* d = dst + j * hd;
      if (round) {
        for (int c = 0; c < hd; ++c) d[c] = round_bf16(src[c]);
      } else {
        memcpy(d, src, sizeof(float) * size_t(hd));
      }
    }
  }
  static void pack_k(const AttentionArgs& a, int64_t b, int h, int64_t j0, int64_t j1, bool round,
                     float* dst) {
    pack_rows(head_k(a, b, h), a.ld_k, j0, j1, a.head_dim, round, dst);
  }
  static void pack_v(const AttentionArgs& a, int64_t b, int h, int64_t j0, int64_t j1, bool round,
                     float* dst) {
    pack_rows(head_v(a, b, h), a.ld_v, j0, j1, a.head_dim, round, dst);
  }

  template <int QV>
  static void pack_q(const AttentionArgs& a, int64_t b, int h, int64_t i0, int64_t nq, bool round,
                     FlashScratch& sc) {
    constexpr int QT = QV * W;
    const int hd = a.head_dim;
    const int64_t ldq = a.ld_q;
    const float* q = head_q(a, b, h) + i0 * ldq;
    float* qt = sc.qt.get<float>(size_t(hd) * QT);
    for (int c = 0; c < hd; ++c) {
      for (int64_t i = 0; i < QT; ++i) {
        float x = i < nq ? q[i * ldq + c] : 0.0f;
        qt[c * QT + i] = round ? round_bf16(x) : x;
      }
    }
  }

  // S^T rows j..j+R-1 for all QT queries: R broadcasts x QV vector loads -> R*QV FMAs per c.
  template <int QV, int R>
  static void qk_micro(const float* qt, const float* k, int64_t ldk, int hd, float* s) {
    constexpr int QT = QV * W;
    V acc[R][QV];
    for (int r = 0; r < R; ++r)
      for (int v = 0; v < QV; ++v) acc[r][v] = Ops::zero();
    for (int c = 0; c < hd; ++c) {
      V qv[QV];
      for (int v = 0; v < QV; ++v) qv[v] = Ops::load(qt + c * QT + v * W);
      for (int r = 0; r < R; ++r) {
        const V kb = Ops::set1(k[r * ldk + c]);
        for (int v = 0; v < QV; ++v) acc[r][v] = Ops::fmadd(kb, qv[v], acc[r][v]);
      }
    }
    for (int r = 0; r < R; ++r)
      for (int v = 0; v < QV; ++v) Ops::store(s + r * QT + v * W, acc[r][v]);
  }

  template <int QV>
  static void qk(const float* kpack, int64_t j0, int nk, int hd, FlashScratch& sc, float* s) {
    constexpr int QT = QV * W, RK = Ops::kRK;
    const float* qt = static_cast<const float*>(sc.qt.p);
    const float* k = kpack + j0 * hd;
    const int64_t ldk = hd;
    int j = 0;
    for (; j + RK <= nk; j += RK) qk_micro<QV, RK>(qt, k + j * ldk, ldk, hd, s + j * QT);
    for (; j < nk; ++j) qk_micro<QV, 1>(qt, k + j * ldk, ldk, hd, s + j * QT);
  }

  // O^T rows c0..c0+R-1 += sum_j v[j][c] P^T[j]: R broadcasts x QV vector loads per key.
  template <int QV, int R>
  static void pv_micro(const float* v, int64_t ldv, int nk, const float* p, float* ot) {
    constexpr int QT = QV * W;
    // The block's sum starts from zero and is added to O^T once: over 40k keys the running
    // output then takes n_kv / block roundings instead of n_kv (error 8e-6 -> ~1e-6).
    V acc[R][QV];
    for (int r = 0; r < R; ++r)
      for (int u = 0; u < QV; ++u) acc[r][u] = Ops::zero();
    for (int j = 0; j < nk; ++j) {
      V pv[QV];
      for (int u = 0; u < QV; ++u) pv[u] = Ops::load(p + j * QT + u * W);
      for (int r = 0; r < R; ++r) {
        const V vb = Ops::set1(v[j * ldv + r]);
        for (int u = 0; u < QV; ++u) acc[r][u] = Ops::fmadd(vb, pv[u], acc[r][u]);
      }
    }
    for (int r = 0; r < R; ++r)
      for (int u = 0; u < QV; ++u)
        Ops::store(ot + r * QT + u * W, Ops::add(Ops::load(ot + r * QT + u * W), acc[r][u]));
  }

  template <int QV>
  static void pv(const float* vpack, int64_t j0, int nk, int hd, const float* p, FlashScratch&,
                 float* ot) {
    constexpr int QT = QV * W, RC = Ops::kRC;
    const float* v = vpack + j0 * hd;
    const int64_t ldv = hd;
    int c = 0;
    for (; c + RC <= hd; c += RC) pv_micro<QV, RC>(v + c, ldv, nk, p, ot + c * QT);
    // hd is a multiple of 16: the tail is hd % RC dims, handled 2 or 1 at a time.
    for (; c + 2 <= hd; c += 2) pv_micro<QV, 2>(v + c, ldv, nk, p, ot + c * QT);
    for (; c < hd; ++c) pv_micro<QV, 1>(v + c, ldv, nk, p, ot + c * QT);
  }
};

}  // namespace
}  // namespace kern
}  // namespace ffvo
