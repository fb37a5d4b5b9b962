// Argument checks, kernel choice and the unfused reference of attention.h.
#include "ffvo/runtime/attention.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "attention_int8.h"
#include "attn_kernels.h"
#include "kernels_neon.h"
#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/gemm.h"
#include "ffvo/runtime/half.h"
#include "ffvo/runtime/op_counters.h"
#include "ffvo/runtime/thread_pool.h"

namespace ffvo {
namespace {

[[noreturn]] void fail(const std::string& what) { throw Error("attention: " + what); }

// Byte range [lo, hi) touched by an operand, for the overlap check.
void span_of(const float* p, int64_t batch, int64_t bstride, int64_t rows, int64_t ld,
             int64_t width, const char** lo, const char** hi) {
  const int64_t last = (batch - 1) * bstride + (rows - 1) * ld + width;
  *lo = reinterpret_cast<const char*>(p);
  *hi = reinterpret_cast<const char*>(p + last);
}

void check(const AttentionArgs& a) {
  if (a.batch < 1 || a.n_q < 0 || a.n_kv < 0) fail("batch must be >= 1 and sizes >= 0");
  if (a.heads < 1) fail("heads must be >= 1");
  if (a.head_dim < 16 || a.head_dim > 128 || a.head_dim % 16 != 0) {
    fail("head_dim " + std::to_string(a.head_dim) + " is not a multiple of 16 in [16, 128]");
  }
  if (!(a.scale > 0.0f) || !std::isfinite(a.scale)) fail("scale must be finite and > 0");
  if (a.n_q == 0) return;
  if (a.n_kv == 0) fail("no keys for " + std::to_string(a.n_q) + " queries");
  if (!a.q || !a.k || !a.v || !a.o) fail("null q, k, v or o");
  const int64_t width = int64_t(a.heads) * a.head_dim;
  const struct { const char* name; int64_t ld, bs, rows; } ops[] = {
      {"q", a.ld_q, a.batch_q, a.n_q}, {"k", a.ld_k, a.batch_k, a.n_kv},
      {"v", a.ld_v, a.batch_v, a.n_kv}, {"o", a.ld_o, a.batch_o, a.n_q}};
  for (const auto& op : ops) {
    if (op.ld < width) {
      fail(std::string(op.name) + " row stride " + std::to_string(op.ld) + " < heads*head_dim " +
           std::to_string(width));
    }
    if (a.batch > 1 && op.bs < (op.rows - 1) * op.ld + width) {
      fail(std::string(op.name) + " batch stride " + std::to_string(op.bs) +
           " overlaps the previous sequence");
    }
  }
  const char *olo, *ohi;
  span_of(a.o, a.batch, a.batch_o, a.n_q, a.ld_o, width, &olo, &ohi);
  const struct { const char* name; const float* p; int64_t bs, rows, ld; } ins[] = {
      {"q", a.q, a.batch_q, a.n_q, a.ld_q}, {"k", a.k, a.batch_k, a.n_kv, a.ld_k},
      {"v", a.v, a.batch_v, a.n_kv, a.ld_v}};
  for (const auto& in : ins) {
    const char *lo, *hi;
    span_of(in.p, a.batch, in.bs, in.rows, in.ld, width, &lo, &hi);
    if (lo < ohi && olo < hi) fail(std::string("output overlaps ") + in.name);
  }
  if ((a.kv_begin == nullptr) != (a.kv_end == nullptr)) fail("kv_begin and kv_end: both or neither");
  if (a.kv_begin) {
    for (int64_t i = 0; i < a.n_q; ++i) {
      if (a.kv_begin[i] < 0 || a.kv_begin[i] >= a.kv_end[i] || a.kv_end[i] > a.n_kv) {
        fail("query " + std::to_string(i) + " has key window [" + std::to_string(a.kv_begin[i]) +
             ", " + std::to_string(a.kv_end[i]) + ") outside [0, " + std::to_string(a.n_kv) +
             ") or empty");
      }
    }
  }
}

bool reference_requested() {
  const char* e = std::getenv("FFVO_ATTN");
  if (!e || !*e || std::strcmp(e, "flash") == 0) return false;
  if (std::strcmp(e, "reference") == 0) return true;
  throw Error(std::string("FFVO_ATTN: unknown value '") + e + "' (flash or reference)");
}

#if defined(__x86_64__) || defined(_M_X64)
bool amx_attention(Isa isa) {
  return isa >= Isa::Bf16 && amx_allowed() && kern::attn_flash_amx_available();
}
#endif

}  // namespace

bool attention_bf16_fast() {
#if defined(__x86_64__) || defined(_M_X64)
  if (amx_attention(active_isa())) return true;
#endif
  return bf16_arithmetic_fast();
}

const char* attention_precision_name(AttnPrecision p) {
  switch (p) {
    case AttnPrecision::BF16: return "bf16";
    case AttnPrecision::INT8: return "int8";
    default: return "f32";
  }
}

namespace {
// Whether the active level is at least this x86 level (false on other architectures, whose INT8
// attention is the emulation).
bool x86_level_at_least(Isa level) {
#if defined(__x86_64__) || defined(_M_X64)
  return active_isa() >= level;
#else
  (void)level;
  return false;
#endif
}
}  // namespace

bool attention_int8_fast() { return x86_level_at_least(Isa::Vnni); }

bool attention_int8_pv_bf16() { return x86_level_at_least(Isa::Bf16); }

namespace {

// The f32 kernel's name at the active level, with what a precision adds to it.
const char* f32_kernel_name(Isa isa, bool bf16, bool int8) {
#if defined(__x86_64__) || defined(_M_X64)
  if (isa >= Isa::Avx512) {
    return bf16 ? "flash_f32_avx512_bf16rounded" : int8 ? "flash_f32_avx512_int8qk" : "flash_f32_avx512";
  }
  if (isa >= Isa::Avx2) {
    return bf16 ? "flash_f32_avx2_bf16rounded" : int8 ? "flash_f32_avx2_int8qk" : "flash_f32_avx2";
  }
#endif
#if defined(__aarch64__)
  if (isa >= Isa::Neon) {
    return bf16 ? "flash_f32_neon_bf16rounded" : int8 ? "flash_f32_neon_int8qk" : "flash_f32_neon";
  }
#endif
  (void)isa;
  return bf16 ? "flash_f32_generic_bf16rounded" : int8 ? "flash_f32_generic_int8qk" : "flash_f32_generic";
}

// The f32 flash kernel of the active level (emulate_bf16: the BF16 precision's rounding).
void run_f32_kernel(const AttentionArgs& a, bool emulate_bf16, ThreadPool* pool) {
#if defined(__x86_64__) || defined(_M_X64)
  const Isa isa = active_isa();
  if (isa >= Isa::Avx512) return kern::attn_flash_avx512(a, emulate_bf16, pool);
  if (isa >= Isa::Avx2) return kern::attn_flash_avx2(a, emulate_bf16, pool);
#endif
#if defined(__aarch64__)
  if (active_isa() >= Isa::Neon) return kern::attn_flash_neon(a, emulate_bf16, pool);
#endif
  kern::attn_flash_generic(a, emulate_bf16, pool);
}

void run_int8(const AttentionArgs& a, ThreadPool* pool) {
  const Int8QueryKeys qk(a, pool);
#if defined(__x86_64__) || defined(_M_X64)
  if (attention_int8_pv_bf16()) return kern::attn_flash_int8_bf16(a, qk.view(), pool);
  if (attention_int8_fast()) return kern::attn_flash_int8_vnni(a, qk.view(), pool);
#endif
  std::vector<float> q, k;
  run_f32_kernel(qk.dequantized(a, &q, &k), false, pool);
}

}  // namespace

const char* attention_kernel_name(AttnPrecision precision) {
  if (reference_requested()) return "reference";
  const Isa isa = active_isa();
  const bool bf16 = precision == AttnPrecision::BF16;
  const bool int8 = precision == AttnPrecision::INT8;
#if defined(__x86_64__) || defined(_M_X64)
  if (int8 && attention_int8_pv_bf16()) return "flash_int8qk_vnni_bf16pv";
  if (int8 && attention_int8_fast()) return "flash_int8qk_vnni";
  if (bf16 && amx_attention(isa)) return "flash_bf16_amx";
  if (bf16 && isa >= Isa::Bf16) return "flash_bf16_vdpbf16ps";
#endif
  return f32_kernel_name(isa, bf16, int8);
}

void attention(const AttentionArgs& a, ThreadPool* pool) {
  check(a);
  if (a.n_q == 0) return;
  if (op_counting_enabled()) {  // f32 q, k, v read and o written once
    const uint64_t row = 4 * uint64_t(a.heads) * uint64_t(a.head_dim) * uint64_t(a.batch);
    count_attention_op(attention_flops(a), row * (2 * uint64_t(a.n_q) + 2 * uint64_t(a.n_kv)),
                       peak_for_attention(a.precision));
  }
  if (reference_requested()) {
    attention_reference(a, pool);
    return;
  }
  if (a.precision == AttnPrecision::INT8) return run_int8(a, pool);
  const bool bf16 = a.precision == AttnPrecision::BF16;
#if defined(__x86_64__) || defined(_M_X64)
  const Isa isa = active_isa();
  if (bf16 && amx_attention(isa)) return kern::attn_flash_amx_bf16(a, pool);
  if (bf16 && isa >= Isa::Bf16) return kern::attn_flash_bf16(a, pool);
#endif
  run_f32_kernel(a, bf16, pool);
}

void attention_reference(const AttentionArgs& a, ThreadPool* pool) {
  check(a);
  if (a.n_q == 0) return;
  if (a.precision == AttnPrecision::INT8) {
    const Int8QueryKeys qk(a, pool);
    std::vector<float> q, k;
    return attention_reference(qk.dequantized(a, &q, &k), pool);
  }
  const bool bf16 = a.precision == AttnPrecision::BF16;
  auto rd = [bf16](float x) { return bf16 ? double(bf16_to_f32(f32_to_bf16(x))) : double(x); };
  const int hd = a.head_dim;
  parallel_for(pool, a.batch * a.n_q, [&](int64_t t, int) {
    const int64_t b = t / a.n_q, i = t % a.n_q;
    const int64_t j0 = a.kv_begin ? a.kv_begin[i] : 0, j1 = a.kv_end ? a.kv_end[i] : a.n_kv;
    std::vector<double> s(static_cast<size_t>(j1 - j0)), acc(static_cast<size_t>(hd));
    for (int h = 0; h < a.heads; ++h) {
      const float* q = a.q + b * a.batch_q + i * a.ld_q + int64_t(h) * hd;
      double mx = -INFINITY;
      for (int64_t j = j0; j < j1; ++j) {
        const float* k = a.k + b * a.batch_k + j * a.ld_k + int64_t(h) * hd;
        double d = 0;
        for (int c = 0; c < hd; ++c) d += rd(q[c]) * rd(k[c]);
        s[size_t(j - j0)] = d * double(a.scale);
        mx = std::max(mx, s[size_t(j - j0)]);
      }
      double sum = 0;
      for (double& x : s) {
        x = std::exp(x - mx);
        sum += x;
      }
      std::fill(acc.begin(), acc.end(), 0.0);
      for (int64_t j = j0; j < j1; ++j) {
        const float* v = a.v + b * a.batch_v + j * a.ld_v + int64_t(h) * hd;
        const double p = s[size_t(j - j0)];
        for (int c = 0; c < hd; ++c) acc[size_t(c)] += p * rd(v[c]);
      }
      float* o = a.o + b * a.batch_o + i * a.ld_o + int64_t(h) * hd;
      for (int c = 0; c < hd; ++c) o[c] = float(acc[size_t(c)] / sum);
    }
  });
}

double attention_flops(const AttentionArgs& a) {
  double pairs = 0;
  if (a.kv_begin) {
    for (int64_t i = 0; i < a.n_q; ++i) pairs += double(a.kv_end[i] - a.kv_begin[i]);
  } else {
    pairs = double(a.n_q) * double(a.n_kv);
  }
  return 4.0 * pairs * double(a.head_dim) * double(a.heads) * double(a.batch);
}

}  // namespace ffvo
