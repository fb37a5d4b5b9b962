// The runtime's op counters (ffvo/runtime/op_counters.h): linear() / linear_q() count exactly
// 2·M·N·K and the bytes they stream, attention() its (windowed) query-key pairs, nothing is
// counted while counting is off, and calls land in the part of the innermost open scope, also
// when a pool worker makes them; the scopes' wall times do not double count nesting.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include "ffvo/runtime/attention.h"
#include "ffvo/runtime/gemm.h"
#include "ffvo/runtime/op_counters.h"
#include "ffvo/runtime/quant_rows.h"
#include "ffvo/runtime/thread_pool.h"

using namespace ffvo;

namespace {

// Counting on and zeroed for the test, off again afterwards (the counters are process-wide).
class OpCounters : public ::testing::Test {
 protected:
  void SetUp() override {
    set_op_counting(true);
    reset_op_counters();
  }
  void TearDown() override {
    set_op_counting(false);
    reset_op_counters();
  }
};

std::vector<float> ramp(size_t n, float step) {
  std::vector<float> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = float(int(i % 17) - 8) * step;
  return v;
}

uint64_t total_gemm_flops() {
  uint64_t s = 0;
  for (int p = 0; p < kOpPartCount; ++p) s += op_counters(OpPart(p)).gemm_flops;
  return s;
}

constexpr int64_t kM = 13, kN = 37, kK = 29;  // odd: a partial panel, K not a multiple of 4

}  // namespace

TEST_F(OpCounters, LinearCountsTwoMnkAndItsBytes) {
  const std::vector<float> w = ramp(size_t(kN * kK), 0.01f), a = ramp(size_t(kM * kK), 0.1f);
  std::vector<float> c(size_t(kM * kN));
  const PackedLinear pw = pack_linear(WeightType::F32, w.data(), kN, kK, nullptr, nullptr, nullptr);
  linear(a.data(), kK, kM, pw, c.data(), kN, Epilogue{}, nullptr);
  const OpPartCounts o = op_counters(OpPart::Other);
  EXPECT_EQ(o.gemm_flops, uint64_t(2 * kM * kN * kK));
  EXPECT_EQ(o.gemm_calls, 1u);
  EXPECT_EQ(o.gemm_bytes, uint64_t(pw.bytes()) + uint64_t(4 * kM * kK) + uint64_t(4 * kM * kN));
  EXPECT_EQ(o.attn_flops, 0u);

  // S8 through linear() (quantized inside) and linear_q(): the same FLOPs each, counted once.
  std::vector<int8_t> q(size_t(kN * kK));
  for (size_t i = 0; i < q.size(); ++i) q[i] = int8_t(int(i % 101) - 50);
  const std::vector<float> scale(size_t(kN), 0.02f);
  const PackedLinear p8 = pack_linear(WeightType::S8, q.data(), kN, kK, scale.data(), nullptr, nullptr);
  reset_op_counters();
  linear(a.data(), kK, kM, p8, c.data(), kN, Epilogue{}, nullptr);
  EXPECT_EQ(op_counters(OpPart::Other).gemm_flops, uint64_t(2 * kM * kN * kK));
  EXPECT_EQ(op_counters(OpPart::Other).gemm_calls, 1u);

  QuantizedRows qr;
  qr.ld = quant_k_padded(kK);
  std::vector<uint8_t> qbuf(size_t(kM * qr.ld));
  std::vector<float> qs(static_cast<size_t>(kM));
  std::vector<int32_t> qz(static_cast<size_t>(kM));
  qr.q = qbuf.data();
  qr.scale = qs.data();
  qr.zero = qz.data();
  set_op_counting(false);  // quantize_rows is not a GEMM anyway; this checks it stays quiet
  quantize_rows(a.data(), kK, kM, kK, &qr, nullptr);
  set_op_counting(true);
  reset_op_counters();
  linear_q(qr, p8, c.data(), kN, Epilogue{}, nullptr);
  const OpPartCounts oq = op_counters(OpPart::Other);
  EXPECT_EQ(oq.gemm_flops, uint64_t(2 * kM * kN * kK));
  EXPECT_EQ(oq.gemm_bytes, uint64_t(p8.bytes()) + uint64_t(kM * (qr.k_padded + 8)) +
                               uint64_t(4 * kM * kN));
}

TEST_F(OpCounters, NothingCountedWhenDisabled) {
  const std::vector<float> w = ramp(size_t(kN * kK), 0.01f), a = ramp(size_t(kM * kK), 0.1f);
  std::vector<float> c(size_t(kM * kN));
  const PackedLinear pw = pack_linear(WeightType::F32, w.data(), kN, kK, nullptr, nullptr, nullptr);
  set_op_counting(false);
  EXPECT_FALSE(op_counting_enabled());
  {
    OpPartScope s(OpPart::Encoder);
    EXPECT_EQ(current_op_part(), OpPart::Other);  // a scope opened while off does nothing
    linear(a.data(), kK, kM, pw, c.data(), kN, Epilogue{}, nullptr);
  }
  for (int p = 0; p < kOpPartCount; ++p) {
    const OpPartCounts o = op_counters(OpPart(p));
    EXPECT_EQ(o.gemm_flops + o.gemm_bytes + o.gemm_calls + o.attn_flops + o.attn_calls, 0u)
        << op_part_name(OpPart(p));
    EXPECT_EQ(o.seconds, 0.0) << op_part_name(OpPart(p));
  }
}

TEST_F(OpCounters, CallsGoToTheInnermostScopeAlsoFromPoolWorkers) {
  const std::vector<float> w = ramp(size_t(kN * kK), 0.01f), a = ramp(size_t(kM * kK), 0.1f);
  const PackedLinear pw = pack_linear(WeightType::F32, w.data(), kN, kK, nullptr, nullptr, nullptr);
  std::vector<float> c(size_t(4 * kM * kN));
  ThreadPool pool(2);
  const uint64_t one = uint64_t(2 * kM * kN * kK);
  {
    OpPartScope enc(OpPart::Encoder);
    EXPECT_EQ(current_op_part(), OpPart::Encoder);
    linear(a.data(), kK, kM, pw, c.data(), kN, Epilogue{}, &pool);
    {
      OpPartScope glob(OpPart::DecoderGlobal);
      // Serial GEMMs on the pool's workers (the model's frame-parallel encoder and heads).
      parallel_for(&pool, 4, [&](int64_t i, int) {
        linear(a.data(), kK, kM, pw, c.data() + i * kM * kN, kN, Epilogue{}, nullptr);
      });
    }
    EXPECT_EQ(current_op_part(), OpPart::Encoder);
    linear(a.data(), kK, kM, pw, c.data(), kN, Epilogue{}, nullptr);
  }
  EXPECT_EQ(current_op_part(), OpPart::Other);
  linear(a.data(), kK, kM, pw, c.data(), kN, Epilogue{}, nullptr);
  EXPECT_EQ(op_counters(OpPart::Encoder).gemm_flops, 2 * one);
  EXPECT_EQ(op_counters(OpPart::Encoder).gemm_calls, 2u);
  EXPECT_EQ(op_counters(OpPart::DecoderGlobal).gemm_flops, 4 * one);
  EXPECT_EQ(op_counters(OpPart::Other).gemm_flops, one);
  EXPECT_EQ(op_counters(OpPart::Heads).gemm_flops, 0u);
  EXPECT_EQ(total_gemm_flops(), 7 * one);
}

TEST_F(OpCounters, AttentionCountsTheKeysItVisits) {
  const int heads = 2, hd = 16;
  const int64_t nq = 5, nkv = 9, width = heads * hd;
  const std::vector<float> q = ramp(size_t(nq * width), 0.05f), kv = ramp(size_t(nkv * width), 0.03f);
  std::vector<float> o(size_t(nq * width));
  AttentionArgs a;
  a.q = q.data();
  a.k = a.v = kv.data();
  a.o = o.data();
  a.ld_q = a.ld_k = a.ld_v = a.ld_o = width;
  a.n_q = nq;
  a.n_kv = nkv;
  a.heads = heads;
  a.head_dim = hd;
  a.scale = 0.25f;
  {
    OpPartScope s(OpPart::PoseDecoder);
    attention(a, nullptr);
  }
  OpPartCounts c = op_counters(OpPart::PoseDecoder);
  EXPECT_EQ(c.attn_flops, uint64_t(4 * nq * nkv * hd * heads));
  EXPECT_EQ(c.attn_bytes, uint64_t(4 * width * (2 * nq + 2 * nkv)));
  EXPECT_EQ(c.attn_calls, 1u);
  EXPECT_EQ(c.gemm_flops, 0u);

  // Per-query windows: only the keys in each window count.
  const std::vector<int64_t> begin = {0, 1, 2, 3, 4}, end = {1, 3, 5, 7, 9};  // 1+2+3+4+5 keys
  a.kv_begin = begin.data();
  a.kv_end = end.data();
  reset_op_counters();
  attention(a, nullptr);
  c = op_counters(OpPart::Other);
  EXPECT_EQ(c.attn_flops, uint64_t(4 * 15 * hd * heads));
}

TEST_F(OpCounters, NestedScopeTimeIsNotCountedTwice) {
  auto sleep_ms = [](int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); };
  const auto t0 = std::chrono::steady_clock::now();
  {
    OpPartScope outer(OpPart::Heads);
    sleep_ms(30);
    {
      OpPartScope inner(OpPart::PoseDecoder);
      sleep_ms(60);
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double outer = op_counters(OpPart::Heads).seconds, inner = op_counters(OpPart::PoseDecoder).seconds;
  EXPECT_GE(outer, 0.029);
  EXPECT_GE(inner, 0.059);
  EXPECT_LE(outer + inner, wall + 1e-6);  // the outer scope's time excludes the inner one's
  EXPECT_EQ(op_counters(OpPart::Other).seconds, 0.0);  // time outside every scope is not charged
  EXPECT_STREQ(op_part_name(OpPart::DecoderFrame), "decoder_frame");
}
