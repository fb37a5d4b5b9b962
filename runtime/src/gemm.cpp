// GEMM driver: picks the kernel for the active ISA level, prepares the activations (per-token
// u8 quantization, bf16 rounding) in per-thread scratch, and splits the work into tasks of
// (row chunk × 64-column panel) claimed by the thread pool.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "ffvo/runtime/arena.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/op_counters.h"
#include "gemm_kernels.h"
#include "gemm_kernels_neon.h"

namespace ffvo {

using namespace gemm_detail;

namespace {

bool verbose() {
  static const bool v = [] {
    const char* s = std::getenv("FFVO_VERBOSE");
    return s && *s && *s != '0';
  }();
  return v;
}

std::atomic<int> g_bf16_path{int(Bf16Path::Auto)};

#if defined(__x86_64__)  // the bf16 dot and AMX paths exist on x86 only
bool bf16_dot_wanted() {
  const Bf16Path p = Bf16Path(g_bf16_path.load(std::memory_order_relaxed));
  if (p != Bf16Path::Auto) return p == Bf16Path::Dot;
  static const bool auto_dot = [] {
    const char* s = std::getenv("FFVO_BF16_DOT");
    if (s && *s) return *s != '0';
    return cpu_features().brand.find("Intel") == std::string::npos;
  }();
  return auto_dot;
}
#endif

// s8_narrow: the S8 layer's weights fit 7 bits (PackedLinear::s8_narrow), so the AVX2 level can
// use vpmaddubsw without saturation.
GemmKernel select_kernel(WeightType t, bool s8_narrow = false) {
  (void)s8_narrow;  // x86 only
  const Isa isa = active_isa();
  GemmKernel k;
  bool found = false;
#if defined(__x86_64__)
  if (!found && isa >= Isa::Bf16 && t == WeightType::S8 && amx_allowed()) found = gemm_kernel_u8s8_amx(&k);
  if (!found && isa >= Isa::Bf16 && (t != WeightType::BF16 || bf16_dot_wanted()))
    found = gemm_kernels_bf16(t, &k);
  if (!found && isa >= Isa::Vnni) found = gemm_kernels_vnni(t, &k);
  if (!found && isa >= Isa::Avx512) found = gemm_kernels_avx512(t, &k);
  if (!found && isa >= Isa::Avx2 && t == WeightType::S8 && s8_narrow)
    found = gemm_kernel_u8s8_narrow_avx2(&k);
  if (!found && isa >= Isa::Avx2) found = gemm_kernels_avx2(t, &k);
#endif
#if defined(__aarch64__)
  if (!found && isa >= Isa::NeonFp16) found = gemm_kernels_neon_fp16(t, &k);
  if (!found && isa >= Isa::NeonDot) found = gemm_kernels_neon_dot(t, &k);
  if (!found && isa >= Isa::Neon) found = gemm_kernels_neon(t, &k);
#endif
  if (!found) gemm_kernels_generic(t, &k);
  if (verbose()) {  // once per (weight type, isa, kernel); the names are string literals
    static std::mutex mu;
    static std::vector<std::pair<int, const char*>> logged;
    std::lock_guard<std::mutex> lk(mu);
    const std::pair<int, const char*> key{int(t) * 8 + int(isa), k.name};
    if (std::find(logged.begin(), logged.end(), key) == logged.end()) {
      logged.push_back(key);
      std::fprintf(stderr, "ffvo: gemm %s weights at isa %s -> %s\n", weight_type_name(t),
                   isa_name(isa), k.name);
    }
  }
  return k;
}

QuantRowsFn select_quant() {
#if defined(__x86_64__)
  if (active_isa() >= Isa::Avx512) return quant_rows_avx512;
  if (active_isa() >= Isa::Avx2) return quant_rows_avx2;
#endif
  return quant_rows_generic;
}

// Scratch for prepared activations, one per calling thread: grows to the largest shape seen,
// then is reused, so steady-state calls do not allocate.
Arena& scratch() {
  thread_local Arena arena;
  return arena;
}

int64_t round_up(int64_t x, int64_t a) { return (x + a - 1) / a * a; }

// Rows per task: an A chunk of about 1 MiB stays in L2 while all panels stream past it; more
// chunks only when there are too few tasks to keep every thread busy.
int64_t chunk_rows(int64_t m, int64_t row_bytes, int mr, int64_t panels, int threads) {
  const int64_t budget = int64_t(1) << 20;
  const int64_t step = mr > 1 ? mr : 1;
  const int64_t cap = step > 6 ? round_up(kTaskRowsMax, step) : kTaskRowsMax;
  int64_t mc_max = budget / (row_bytes > 0 ? row_bytes : 1);
  if (mc_max > cap) mc_max = cap;
  mc_max = mc_max / step * step;
  if (mc_max < step) mc_max = step;
  int64_t chunks = (m + mc_max - 1) / mc_max;
  while (chunks * panels < 4 * threads && (m + chunks) / (chunks + 1) >= step) ++chunks;
  int64_t mc = round_up((m + chunks - 1) / chunks, step);
  return mc < m ? mc : m;
}

void run_tasks(const GemmKernel& k, const GemmArgs& g, int64_t m, int64_t row_bytes,
               int64_t panels, ThreadPool* pool) {
  const int threads = pool ? pool->n_threads() : 1;
  const int64_t mc = chunk_rows(m, row_bytes, k.mr, panels, threads);
  const int64_t chunks = (m + mc - 1) / mc;
  parallel_for(pool, chunks * panels, [&](int64_t t, int) {
    const int64_t chunk = t / panels, p = t % panels;
    const int64_t m0 = chunk * mc, m1 = m0 + mc < m ? m0 + mc : m;
    k.fn(g, p, m0, m1);
  });
}

void check_output(const PackedLinear& w, float* c, int64_t ldc, const Epilogue& ep) {
  if (!c && !ep.bf16_out) throw Error("linear: no output (C and bf16_out are both null)");
  if (c && ldc < w.n()) throw Error("linear: ldc " + std::to_string(ldc) + " < N " + std::to_string(w.n()));
  if (ep.bf16_out && ep.ld_bf16 < w.n()) throw Error("linear: ld_bf16 < N");
  if (ep.residual && ep.ld_residual < w.n()) throw Error("linear: ld_residual < N");
}

GemmArgs base_args(const PackedLinear& w, float* c, int64_t ldc, const Epilogue& ep) {
  GemmArgs g;
  g.k = w.k();
  g.n = w.n();
  g.w = w.data();
  g.panel_bytes = w.panel_bytes();
  g.c = c;
  g.ldc = ldc;
  g.ep = ep;
  return g;
}

// Bytes one call streams (op_counters.h): the packed weights, the activations (a_bytes), the
// outputs written (f32 C and / or bf16) and the residual read by the epilogue.
uint64_t call_bytes(const PackedLinear& w, int64_t m, uint64_t a_bytes, const float* c,
                    const Epilogue& ep) {
  const uint64_t mn = uint64_t(m) * uint64_t(w.n());
  return uint64_t(w.bytes()) + a_bytes + (c ? 4 * mn : 0) + (ep.bf16_out ? 2 * mn : 0) +
         (ep.residual ? 4 * mn : 0);
}

void run_q(const QuantizedRows& a, const PackedLinear& w, GemmArgs g, ThreadPool* pool) {
  if (w.type() != WeightType::S8) throw Error("linear_q: layer weights are not s8");
  if (a.k != w.k())
    throw Error("linear_q: activations have K=" + std::to_string(a.k) + ", layer has K=" +
                std::to_string(w.k()));
  if (a.k_padded != quant_k_padded(a.k) || a.ld < a.k_padded || (a.m > 0 && (!a.q || !a.scale || !a.zero)))
    throw Error("linear_q: malformed QuantizedRows (k_padded, ld or null buffers)");
  if (a.m == 0) return;
  const GemmKernel k = select_kernel(WeightType::S8, w.s8_narrow());
  g.a_kind = AKind::U8;
  g.a = a.q;
  g.lda = a.ld;
  g.a_scale = a.scale;
  g.a_zero = a.zero;
  run_tasks(k, g, a.m, a.k_padded, w.n_panels(), pool);
}

}  // namespace

void quantize_rows(const float* x, int64_t ld, int64_t m, int64_t k, QuantizedRows* out,
                   ThreadPool* pool) {
  if (!out || k <= 0 || ld < k || (m > 0 && (!x || !out->q || !out->scale || !out->zero)) ||
      out->ld < quant_k_padded(k))
    throw Error("quantize_rows: bad arguments (K=" + std::to_string(k) + ", ld=" +
                std::to_string(ld) + ", out ld=" + std::to_string(out ? out->ld : 0) + ")");
  out->m = m;
  out->k = k;
  out->k_padded = quant_k_padded(k);
  const QuantRowsFn fn = select_quant();
  const int64_t rows_per_task = 16;
  parallel_for(pool, (m + rows_per_task - 1) / rows_per_task, [&](int64_t t, int) {
    const int64_t m0 = t * rows_per_task, m1 = m0 + rows_per_task < m ? m0 + rows_per_task : m;
    fn(x, ld, m0, m1, k, out);
  });
}

void linear(const float* a, int64_t lda, int64_t m, const PackedLinear& w, float* c, int64_t ldc,
            const Epilogue& ep, ThreadPool* pool) {
  if (w.empty()) throw Error("linear: layer is not packed");
  if (m < 0 || (m > 0 && !a) || lda < w.k())
    throw Error("linear: bad activations (M=" + std::to_string(m) + ", lda=" + std::to_string(lda) +
                ", K=" + std::to_string(w.k()) + ")");
  check_output(w, c, ldc, ep);
  if (m == 0) return;
  if (op_counting_enabled())
    count_gemm_op(m, w.n(), w.k(), call_bytes(w, m, 4 * uint64_t(m) * uint64_t(w.k()), c, ep),
                  peak_for_gemm(w));
  GemmArgs g = base_args(w, c, ldc, ep);
  Arena& arena = scratch();
  arena.reset();
  if (w.type() == WeightType::S8) {
    QuantizedRows q;
    q.ld = round_up(quant_k_padded(w.k()), 64);
    q.q = arena.alloc_n<uint8_t>(size_t(m * q.ld));
    q.scale = arena.alloc_n<float>(size_t(m));
    q.zero = arena.alloc_n<int32_t>(size_t(m));
    quantize_rows(a, lda, m, w.k(), &q, pool);
    run_q(q, w, g, pool);
  } else {
    const GemmKernel k = select_kernel(w.type());
#if defined(__x86_64__)  // bf16 activations: the x86 Bf16 level's vdpbf16ps kernels only
    if (k.a_kind == AKind::BF16) {
      const int64_t ld16 = round_up(k_pad2(w.k()), 32);
      uint16_t* a16 = arena.alloc_n<uint16_t>(size_t(m * ld16));
      const int64_t rows_per_task = 16;
      parallel_for(pool, (m + rows_per_task - 1) / rows_per_task, [&](int64_t t, int) {
        const int64_t m0 = t * rows_per_task, m1 = m0 + rows_per_task < m ? m0 + rows_per_task : m;
        to_bf16_rows_bf16(a, lda, m0, m1, w.k(), a16, ld16);
      });
      g.a_kind = AKind::BF16;
      g.a = a16;
      g.lda = ld16;
      run_tasks(k, g, m, ld16 * 2, w.n_panels(), pool);
    } else
#endif
    {
      g.a_kind = AKind::F32;
      g.a = a;
      g.lda = lda;
      run_tasks(k, g, m, w.k() * 4, w.n_panels(), pool);
    }
  }
  arena.reset();
  if (arena.block_count() > 1) arena.consolidate();
}

void linear_q(const QuantizedRows& a, const PackedLinear& w, float* c, int64_t ldc,
              const Epilogue& ep, ThreadPool* pool) {
  if (w.empty()) throw Error("linear_q: layer is not packed");
  check_output(w, c, ldc, ep);
  run_q(a, w, base_args(w, c, ldc, ep), pool);  // checks a against w
  if (op_counting_enabled() && a.m > 0)  // u8 rows + per-row scale and zero point
    count_gemm_op(a.m, w.n(), w.k(),
                  call_bytes(w, a.m, uint64_t(a.m) * (uint64_t(a.k_padded) + 8), c, ep),
                  peak_for_gemm(w));
}

void linear_q_s32(const QuantizedRows& a, const PackedLinear& w, int32_t* acc, int64_t ld_acc,
                  ThreadPool* pool) {
  if (w.empty()) throw Error("linear_q_s32: layer is not packed");
  if (!acc || ld_acc < w.n()) throw Error("linear_q_s32: bad accumulator buffer");
  GemmArgs g = base_args(w, nullptr, 0, Epilogue{});
  g.s32 = acc;
  g.ld_s32 = ld_acc;
  run_q(a, w, g, pool);
}

const char* gemm_kernel_name(WeightType t) { return select_kernel(t).name; }

const char* gemm_kernel_name(const PackedLinear& w) {
  return select_kernel(w.type(), w.type() == WeightType::S8 && w.s8_narrow()).name;
}

S8NarrowMode s8_narrow_mode() {
  static const S8NarrowMode mode = [] {
    const char* s = std::getenv("FFVO_INT8_NARROW");
    if (!s || !*s || std::string(s) == "auto") return S8NarrowMode::Auto;
    if (std::string(s) == "all") return S8NarrowMode::All;
    return *s == '0' ? S8NarrowMode::Off : S8NarrowMode::On;
  }();
  return mode;
}

bool s8_narrow_preferred() {
  const S8NarrowMode m = s8_narrow_mode();
  if (m != S8NarrowMode::Auto) return m != S8NarrowMode::Off;
#if defined(__x86_64__)
  return active_isa() == Isa::Avx2;
#else
  return false;
#endif
}

void set_bf16_path(Bf16Path p) { g_bf16_path.store(int(p), std::memory_order_relaxed); }

bool bf16_arithmetic_fast() {
#if defined(__x86_64__)
  return active_isa() >= Isa::Bf16 && bf16_dot_wanted();
#else
  return false;
#endif
}

bool set_amx_enabled(bool on) {
  set_amx_allowed(on);
#if defined(__x86_64__)
  GemmKernel k;
  return on && active_isa() >= Isa::Bf16 && gemm_kernel_u8s8_amx(&k);
#else
  return false;
#endif
}

}  // namespace ffvo
