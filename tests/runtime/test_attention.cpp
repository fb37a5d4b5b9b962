// Flash attention (the active ISA level's kernel) against the unfused double-precision
// reference at each precision (F32, BF16, INT8): self / cross attention, per-query windows,
// head_dim 16..128, batches, 1 to 40,000 keys, thread-count independence, the FFVO_ATTN switch
// and argument errors; INT8 also against F32 (its quantization error, and the key smoothing).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "ffvo/runtime/attention.h"
#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/thread_pool.h"

namespace {

using ffvo::AttentionArgs;
using ffvo::AttnPrecision;

// One qkv buffer per batch, rows [q | k | v] of 3*heads*hd (as the fused qkv GEMM writes
// them), q optionally from a separate buffer (cross-attention).
struct Problem {
  int64_t batch, n_q, n_kv;
  int heads, hd;
  bool cross;
  std::vector<float> qkv, qbuf, o, ref;
  std::vector<int64_t> kb, ke;
  AttentionArgs a;

  Problem(int64_t batch_, int64_t n_q_, int64_t n_kv_, int heads_, int hd_, bool cross_,
          uint32_t seed, float q_gain = 1.0f)
      : batch(batch_), n_q(n_q_), n_kv(n_kv_), heads(heads_), hd(hd_), cross(cross_) {
    const int64_t w = int64_t(heads) * hd, ld = 3 * w + 5;  // odd padding: unaligned rows
    std::mt19937 rng(seed);
    std::normal_distribution<float> nd(0.0f, 1.0f);
    const int64_t rows = cross ? n_kv : std::max(n_q, n_kv);
    const int64_t bs = rows * ld + 3;
    qkv.resize(size_t(batch * bs));
    for (float& x : qkv) x = nd(rng);
    a.k = qkv.data() + w;
    a.v = qkv.data() + 2 * w;
    a.ld_k = a.ld_v = ld;
    a.batch_k = a.batch_v = bs;
    if (cross) {
      const int64_t qld = w + 7, qbs = n_q * qld;
      qbuf.resize(size_t(batch * qbs));
      for (float& x : qbuf) x = nd(rng) * q_gain;
      a.q = qbuf.data();
      a.ld_q = qld;
      a.batch_q = qbs;
    } else {
      if (q_gain != 1.0f) {
        for (int64_t b = 0; b < batch; ++b)
          for (int64_t i = 0; i < rows; ++i)
            for (int64_t c = 0; c < w; ++c) qkv[size_t(b * bs + i * ld + c)] *= q_gain;
      }
      a.q = qkv.data();
      a.ld_q = ld;
      a.batch_q = bs;
    }
    const int64_t old = w + 1, obs = n_q * old;
    o.assign(size_t(batch * obs), NAN);
    ref.assign(o.size(), NAN);
    a.ld_o = old;
    a.batch_o = obs;
    a.batch = batch;
    a.n_q = n_q;
    a.n_kv = n_kv;
    a.heads = heads;
    a.head_dim = hd;
    a.scale = 1.0f / std::sqrt(float(hd));
  }

  void set_windows(std::vector<int64_t> b, std::vector<int64_t> e) {
    kb = std::move(b);
    ke = std::move(e);
    a.kv_begin = kb.data();
    a.kv_end = ke.data();
  }

  // max |o - ref| / max |ref| over all written outputs.
  double run_and_compare(AttnPrecision p, ffvo::ThreadPool* pool) {
    a.precision = p;
    AttentionArgs r = a;
    r.o = ref.data();
    ffvo::attention_reference(r, pool);
    a.o = o.data();
    ffvo::attention(a, pool);
    double err = 0, mag = 0;
    const int64_t w = int64_t(heads) * hd;
    for (int64_t b = 0; b < batch; ++b) {
      for (int64_t i = 0; i < n_q; ++i) {
        for (int64_t c = 0; c < w; ++c) {
          const size_t k = size_t(b * a.batch_o + i * a.ld_o + c);
          err = std::max(err, double(std::fabs(o[k] - ref[k])));
          mag = std::max(mag, double(std::fabs(ref[k])));
          if (!std::isfinite(o[k])) return INFINITY;
        }
      }
    }
    if (std::getenv("FFVO_TEST_VERBOSE")) {
      std::printf("  n_q %lld n_kv %lld hd %d %s: rel err %.3g\n", (long long)n_q, (long long)n_kv,
                  hd, ffvo::attention_precision_name(p), err / std::max(mag, 1e-30));
    }
    return err / std::max(mag, 1e-30);
  }
};

// bf16 rounds q, k, v and p to 8 significant bits: errors of a few 2^-9 relative to the
// output magnitude are expected; the f32 bound is the one the spec asks for.
constexpr double kTolF32 = 1e-5;
constexpr double kTolBf16 = 1e-2;  // measured worst 2.2e-3 (40,000 keys)
// INT8 against its own reference (the same integers and scales, dequantized, in double): the
// kernel's integer dot is exact, so only f32 roundings differ, as for F32 -- except at the Bf16
// level, whose INT8 kernel runs p.v in bf16 (flash_int8qk_vnni_bf16pv): the BF16 bound there.
double int8_tol() {
  return ffvo::attention_int8_pv_bf16() ? kTolBf16 : kTolF32;
}

constexpr AttnPrecision kPrecisions[] = {AttnPrecision::F32, AttnPrecision::BF16,
                                         AttnPrecision::INT8};
double tol_of(AttnPrecision p) {
  return p == AttnPrecision::F32 ? kTolF32 : p == AttnPrecision::BF16 ? kTolBf16 : int8_tol();
}

class AttentionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ffvo::set_max_isa(ffvo::Isa::Bf16);  // re-reads the FFVO_MAX_ISA cap of this ctest entry
    std::printf("[ attention kernels: f32 %s, bf16 %s, int8 %s ]\n",
                ffvo::attention_kernel_name(AttnPrecision::F32),
                ffvo::attention_kernel_name(AttnPrecision::BF16),
                ffvo::attention_kernel_name(AttnPrecision::INT8));
  }
  ffvo::ThreadPool pool{2};
};

TEST_F(AttentionTest, SelfAttentionShapes) {
  struct Case { int64_t batch, n; int heads, hd; };
  const Case cases[] = {{1, 1, 1, 64},  {1, 2, 1, 16},   {2, 7, 3, 32},   {1, 61, 2, 64},
                        {1, 64, 1, 64}, {1, 65, 2, 128}, {3, 127, 1, 16}, {1, 129, 1, 48},
                        {2, 257, 2, 64}, {1, 300, 1, 80}, {1, 412, 2, 64}};
  uint32_t seed = 1;
  for (const Case& c : cases) {
    for (AttnPrecision p : kPrecisions) {
      Problem pr(c.batch, c.n, c.n, c.heads, c.hd, false, seed++);
      const double e = pr.run_and_compare(p, &pool);
      EXPECT_LE(e, tol_of(p)) << "batch " << c.batch << " n " << c.n << " heads " << c.heads
                              << " hd " << c.hd << " " << ffvo::attention_precision_name(p);
    }
  }
}

TEST_F(AttentionTest, CrossAttentionShapes) {
  struct Case { int64_t n_q, n_kv; int heads, hd; };
  const Case cases[] = {{1, 1, 1, 64},   {14, 700, 2, 64}, {5, 3, 1, 32},  {130, 17, 1, 128},
                        {63, 1000, 1, 16}, {97, 131, 3, 64}, {200, 2, 1, 64}};
  uint32_t seed = 100;
  for (const Case& c : cases) {
    for (AttnPrecision p : kPrecisions) {
      Problem pr(2, c.n_q, c.n_kv, c.heads, c.hd, true, seed++);
      const double e = pr.run_and_compare(p, &pool);
      EXPECT_LE(e, tol_of(p)) << "n_q " << c.n_q << " n_kv " << c.n_kv << " hd " << c.hd << " "
                              << ffvo::attention_precision_name(p);
    }
  }
}

// Peaked scores (large q) whose maximum moves to later key blocks: exercises the rescale of
// the running output when the max grows.
TEST_F(AttentionTest, LargeScoresAndGrowingMax) {
  Problem pr(1, 70, 1100, 2, 64, true, 7, 6.0f);
  for (int64_t j = 0; j < pr.n_kv; ++j) {  // keys grow in magnitude along the sequence
    for (int64_t c = 0; c < 2 * 64; ++c) pr.qkv[size_t(j * pr.a.ld_k + 2 * 64 * 0 + c + 128)] *= 1.0f + float(j) / 300.0f;
  }
  EXPECT_LE(pr.run_and_compare(AttnPrecision::F32, &pool), kTolF32);
  EXPECT_LE(pr.run_and_compare(AttnPrecision::BF16, &pool), kTolBf16);
  EXPECT_LE(pr.run_and_compare(AttnPrecision::INT8, &pool), int8_tol());
}

TEST_F(AttentionTest, PerQueryWindows) {
  // FFVO temporal layout: T frames of L key rows, M camera-token queries per frame, frame t
  // sees frames [t - w, t + w] clipped.
  const int64_t T = 11, L = 23, M = 14, w = 3;
  Problem pr(2, T * M, T * L, 2, 64, true, 11);
  std::vector<int64_t> b, e;
  for (int64_t t = 0; t < T; ++t) {
    for (int64_t m = 0; m < M; ++m) {
      b.push_back(std::max<int64_t>(0, t - w) * L);
      e.push_back(std::min<int64_t>(T, t + w + 1) * L);
    }
  }
  pr.set_windows(b, e);
  EXPECT_LE(pr.run_and_compare(AttnPrecision::F32, &pool), kTolF32);
  EXPECT_LE(pr.run_and_compare(AttnPrecision::BF16, &pool), kTolBf16);
  EXPECT_LE(pr.run_and_compare(AttnPrecision::INT8, &pool), int8_tol());

  // Arbitrary windows, including single keys and windows far apart inside one query tile.
  Problem pr2(1, 150, 600, 1, 32, true, 12);
  std::mt19937 rng(5);
  std::vector<int64_t> b2, e2;
  for (int64_t i = 0; i < 150; ++i) {
    int64_t x = int64_t(rng() % 600), len = 1 + int64_t(rng() % (i % 3 == 0 ? 2 : 300));
    b2.push_back(x);
    e2.push_back(std::min<int64_t>(600, x + len));
  }
  pr2.set_windows(b2, e2);
  EXPECT_LE(pr2.run_and_compare(AttnPrecision::F32, &pool), kTolF32);
  EXPECT_LE(pr2.run_and_compare(AttnPrecision::BF16, &pool), kTolBf16);
  EXPECT_LE(pr2.run_and_compare(AttnPrecision::INT8, &pool), int8_tol());
}

TEST_F(AttentionTest, FortyThousandKeys) {
  Problem pr(1, 3, 40000, 1, 64, true, 21);
  EXPECT_LE(pr.run_and_compare(AttnPrecision::F32, &pool), kTolF32);
  EXPECT_LE(pr.run_and_compare(AttnPrecision::BF16, &pool), kTolBf16);
  EXPECT_LE(pr.run_and_compare(AttnPrecision::INT8, &pool), int8_tol());
}

// max |o_int8 - o_f32| / max |o_f32|, both from the double-precision reference: the error the
// INT8 precision's quantization itself makes (kernel and reference agree to int8_tol() above).
double int8_error_vs_f32(Problem& pr, ffvo::ThreadPool* pool) {
  std::vector<float> f32(pr.o.size(), 0.0f), i8(pr.o.size(), 0.0f);
  AttentionArgs a = pr.a;
  a.precision = AttnPrecision::F32;
  a.o = f32.data();
  ffvo::attention_reference(a, pool);
  a.precision = AttnPrecision::INT8;
  a.o = i8.data();
  ffvo::attention(a, pool);
  double err = 0, mag = 0;
  for (size_t k = 0; k < f32.size(); ++k) {
    err = std::max(err, double(std::fabs(i8[k] - f32[k])));
    mag = std::max(mag, double(std::fabs(f32[k])));
  }
  return err / std::max(mag, 1e-30);
}

// The quantization error of INT8 against F32 is small, and the same whether or not the keys
// share a large channel bias: the mean subtraction removes it before quantization (without
// it, a bias of 20 would leave each key's own part a few of the 127 levels).
TEST_F(AttentionTest, Int8ErrorAgainstF32AndKeySmoothing) {
  Problem plain(1, 200, 3000, 2, 64, true, 61);
  const double e_plain = int8_error_vs_f32(plain, &pool);
  Problem biased(1, 200, 3000, 2, 64, true, 61);
  for (int64_t j = 0; j < biased.n_kv; ++j) {
    for (int64_t c = 0; c < 2 * 64; ++c) biased.qkv[size_t(j * biased.a.ld_k + 2 * 64 + c)] += 20.0f;
  }
  const double e_biased = int8_error_vs_f32(biased, &pool);
  std::printf("  int8 vs f32: %.3g (keys with a channel bias of 20: %.3g)\n", e_plain, e_biased);
  EXPECT_LE(e_plain, 2e-2);
  EXPECT_LE(e_biased, 1.5 * e_plain + 1e-3);
}

TEST_F(AttentionTest, BitwiseIndependentOfThreadCount) {
  for (AttnPrecision p : kPrecisions) {
    Problem pr(2, 150, 150, 3, 64, false, 31);
    pr.a.precision = p;
    std::vector<std::vector<float>> outs;
    for (int threads : {1, 2, 3}) {
      ffvo::ThreadPool tp(threads);
      std::fill(pr.o.begin(), pr.o.end(), 0.0f);
      pr.a.o = pr.o.data();
      ffvo::attention(pr.a, &tp);
      outs.push_back(pr.o);
    }
    std::fill(pr.o.begin(), pr.o.end(), 0.0f);
    ffvo::attention(pr.a, nullptr);
    outs.push_back(pr.o);
    for (size_t i = 1; i < outs.size(); ++i) EXPECT_EQ(outs[0], outs[i]) << "run " << i;
  }
}

TEST_F(AttentionTest, ReferenceSwitch) {
  Problem pr(1, 40, 40, 1, 64, false, 41);
  std::fill(pr.o.begin(), pr.o.end(), 0.0f);  // the padding column is never written
  std::fill(pr.ref.begin(), pr.ref.end(), 0.0f);
  setenv("FFVO_ATTN", "reference", 1);
  EXPECT_STREQ(ffvo::attention_kernel_name(AttnPrecision::F32), "reference");
  pr.a.o = pr.o.data();
  ffvo::attention(pr.a, &pool);
  AttentionArgs r = pr.a;
  r.o = pr.ref.data();
  ffvo::attention_reference(r, &pool);
  EXPECT_EQ(pr.o, pr.ref);
  setenv("FFVO_ATTN", "bogus", 1);
  EXPECT_THROW(ffvo::attention(pr.a, &pool), ffvo::Error);
  unsetenv("FFVO_ATTN");
  EXPECT_STRNE(ffvo::attention_kernel_name(AttnPrecision::F32), "reference");
}

TEST_F(AttentionTest, BadArgumentsThrow) {
  Problem pr(1, 10, 10, 1, 64, false, 51);
  pr.a.o = pr.o.data();
  AttentionArgs a = pr.a;
  a.head_dim = 40;
  EXPECT_THROW(ffvo::attention(a, &pool), ffvo::Error);
  a = pr.a;
  a.ld_q = 10;
  EXPECT_THROW(ffvo::attention(a, &pool), ffvo::Error);
  a = pr.a;
  a.o = const_cast<float*>(a.v);  // output over the inputs
  EXPECT_THROW(ffvo::attention(a, &pool), ffvo::Error);
  a = pr.a;
  a.scale = 0.0f;
  EXPECT_THROW(ffvo::attention(a, &pool), ffvo::Error);
  a = pr.a;
  std::vector<int64_t> b(10, 3), e(10, 3);  // empty windows
  a.kv_begin = b.data();
  a.kv_end = e.data();
  EXPECT_THROW(ffvo::attention(a, &pool), ffvo::Error);
  e.assign(10, 11);  // past n_kv
  EXPECT_THROW(ffvo::attention(a, &pool), ffvo::Error);
  a.kv_end = nullptr;
  EXPECT_THROW(ffvo::attention(a, &pool), ffvo::Error);
  a = pr.a;
  a.n_kv = 0;
  EXPECT_THROW(ffvo::attention(a, &pool), ffvo::Error);
}

}  // namespace
