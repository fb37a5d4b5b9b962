// GEMM benchmark: ffvo linear() against oneDNN matmul and OpenBLAS sgemm, interleaved A/B in
// one process, with the register-loop peak of the instruction family each ffvo kernel computes
// with (ffvo/runtime/peak.h: FMA ymm / zmm, vpmaddubsw or vpmaddwd, VNNI, BF16, AMX, NEON ...)
// measured in the same process around every call (the host is shared, so absolute numbers
// move; % of peak is the figure). oneDNN and OpenBLAS rows are scored against the peak of
// ffvo's default kernel for the type.
//
//   bench_gemm [--threads 1,2] [--reps 3] [--seconds 0.3] [--types f32,bf16,int8]
//              [--shapes 412x3072x1024,...]
//
// Output: one markdown table row per (shape, threads, type, implementation) with min and
// median G(FL)OP/s over the repetitions, the median over repetitions of (rate / the peak
// measured immediately before and after that repetition), and which peak loop that was.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "bench_util.h"
#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/gemm.h"
#include "ffvo/runtime/half.h"
#include "ffvo/runtime/thread_pool.h"
#include "peak.h"

#if FFVO_HAVE_DNNL
#include <oneapi/dnnl/dnnl.hpp>
#endif
#if FFVO_HAVE_BLAS
#include <cblas.h>
#endif

using namespace ffvo;
using namespace ffvo_bench;

namespace {

struct Shape { int64_t m, n, k; };

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i <= s.size()) {
    size_t j = s.find(sep, i);
    if (j == std::string::npos) j = s.size();
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j + 1;
  }
  return out;
}

enum class Type { F32, Bf16, Int8 };
const char* type_name(Type t) { return t == Type::F32 ? "f32" : t == Type::Bf16 ? "bf16" : "int8"; }

// One implementation under test: a name, the peak loop it is scored against, and a call that
// runs the whole GEMM once.
struct Impl {
  Impl(std::string n, PeakKind k, std::function<void()> f) : name(std::move(n)), peak(k), run(std::move(f)) {}
  std::string name;
  PeakKind peak;
  std::function<void()> run;
  std::vector<double> seconds;
  std::vector<double> of_peak;  // rate / the peak measured around it, per repetition
  std::vector<double> peaks;    // that peak, per repetition
};

#if FFVO_HAVE_DNNL
// oneDNN matmul with weights reordered to its preferred layout (format_tag::any) outside the
// timed call, as a model would do at load time.
struct DnnlGemm {
  dnnl::engine eng{dnnl::engine::kind::cpu, 0};
  dnnl::stream strm{eng};
  dnnl::matmul prim;
  dnnl::memory a, w, c;
  std::string impl;

  DnnlGemm(Type t, const Shape& s, const void* a_src, const void* w_nk) {
    using dt = dnnl::memory::data_type;
    using tag = dnnl::memory::format_tag;
    const dt at = t == Type::F32 ? dt::f32 : t == Type::Bf16 ? dt::bf16 : dt::u8;
    const dt wt = t == Type::F32 ? dt::f32 : t == Type::Bf16 ? dt::bf16 : dt::s8;
    const dt ct = t == Type::Int8 ? dt::s32 : dt::f32;
    dnnl::memory::desc a_md({s.m, s.k}, at, tag::ab), c_md({s.m, s.n}, ct, tag::ab);
    dnnl::memory::desc w_any({s.k, s.n}, wt, tag::any), w_user_md({s.k, s.n}, wt, tag::ba);
    dnnl::matmul::primitive_desc pd(dnnl::matmul::desc(a_md, w_any, c_md), eng);
    impl = pd.impl_info_str();
    prim = dnnl::matmul(pd);
    a = dnnl::memory(a_md, eng, const_cast<void*>(a_src));
    c = dnnl::memory(c_md, eng);
    dnnl::memory w_user(w_user_md, eng, const_cast<void*>(w_nk));
    w = dnnl::memory(pd.weights_desc(), eng);
    dnnl::reorder(w_user, w).execute(strm, w_user, w);
    strm.wait();
  }
  void run() {
    prim.execute(strm, {{DNNL_ARG_SRC, a}, {DNNL_ARG_WEIGHTS, w}, {DNNL_ARG_DST, c}});
    strm.wait();
  }
};
#endif

void bench_block(Type type, const Shape& s, ThreadPool* pool, int threads, int reps, double seconds) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> a(size_t(s.m * s.k)), c(size_t(s.m * s.n));
  for (auto& v : a) v = u(rng);
  std::vector<float> w32(size_t(s.n * s.k));
  for (auto& v : w32) v = u(rng) * 0.05f;
  std::vector<uint16_t> w16(w32.size()), a16(a.size());
  std::vector<int8_t> w8(w32.size());
  std::vector<float> w_scale(size_t(s.n), 0.05f / 127.0f);
  for (size_t i = 0; i < w32.size(); ++i) {
    w16[i] = f32_to_bf16(w32[i]);
    w8[i] = int8_t(std::lround(w32[i] / 0.05f * 127.0f));
  }
  for (size_t i = 0; i < a.size(); ++i) a16[i] = f32_to_bf16(a[i]);

  const WeightType wt = type == Type::F32 ? WeightType::F32 : type == Type::Bf16 ? WeightType::BF16 : WeightType::S8;
  const void* wsrc = type == Type::F32 ? static_cast<const void*>(w32.data())
                     : type == Type::Bf16 ? static_cast<const void*>(w16.data())
                                          : static_cast<const void*>(w8.data());
  PackedLinear packed = pack_linear(wt, wsrc, s.n, s.k, type == Type::Int8 ? w_scale.data() : nullptr, nullptr, pool);

  // Pre-quantized activations for the int8 GEMM proper (oneDNN also gets u8 input).
  const int64_t qld = (quant_k_padded(s.k) + 63) / 64 * 64;
  std::vector<uint8_t> q(size_t(s.m * qld));
  std::vector<float> qs(size_t(s.m));
  std::vector<int32_t> qz(size_t(s.m));
  QuantizedRows rows;
  rows.q = q.data();
  rows.scale = qs.data();
  rows.zero = qz.data();
  rows.ld = qld;
  if (type == Type::Int8) quantize_rows(a.data(), s.k, s.m, s.k, &rows, pool);

  // Narrowed int8 weights (gemm.h: narrow_s8_weights), which the AVX2 level runs with vpmaddubsw.
  PackedLinear narrowed;
  if (type == Type::Int8) narrowed = narrow_s8_weights(packed, pool);
  std::vector<Impl> impls;
  if (type == Type::Int8) {
    // The VNNI kernel, then AMX (the default where the CPU has it) on the same packed weights;
    // each closure sets its own path, so the order of runs does not matter.
    set_amx_enabled(false);
    impls.push_back({std::string("ffvo ") + gemm_kernel_name(wt), peak_for_gemm(packed), [&] {
                       set_amx_enabled(false);
                       linear_q(rows, packed, c.data(), s.n, Epilogue{}, pool);
                     }});
    const bool amx = set_amx_enabled(true);
    const PeakKind default_peak = peak_for_gemm(packed);
    if (amx) {
      impls.push_back({std::string("ffvo ") + gemm_kernel_name(wt), default_peak, [&] {
                         set_amx_enabled(true);
                         linear_q(rows, packed, c.data(), s.n, Epilogue{}, pool);
                       }});
    }
    impls.push_back({std::string("ffvo linear() incl. quantize") + (amx ? " (amx)" : ""), default_peak, [&] {
                       set_amx_enabled(true);  // the default path
                       linear(a.data(), s.k, s.m, packed, c.data(), s.n, Epilogue{}, pool);
                     }});
    if (std::string(gemm_kernel_name(narrowed)) != gemm_kernel_name(packed)) {
      impls.push_back({std::string("ffvo ") + gemm_kernel_name(narrowed) + " (narrowed weights)",
                       peak_for_gemm(narrowed), [&] {
                         set_amx_enabled(true);
                         linear_q(rows, narrowed, c.data(), s.n, Epilogue{}, pool);
                       }});
      impls.push_back({"ffvo linear() incl. quantize (narrowed weights)", peak_for_gemm(narrowed), [&] {
                         set_amx_enabled(true);
                         linear(a.data(), s.k, s.m, narrowed, c.data(), s.n, Epilogue{}, pool);
                       }});
    }
  } else if (type == Type::Bf16 && active_isa() >= Isa::Bf16) {
    // Both BF16 paths on the same packed weights: vdpbf16ps, and widened weights with FMA.
    for (Bf16Path path : {Bf16Path::Dot, Bf16Path::Widen}) {
      set_bf16_path(path);
      impls.push_back({std::string("ffvo ") + gemm_kernel_name(wt), peak_for_gemm(packed), [&, path] {
                         set_bf16_path(path);
                         linear(a.data(), s.k, s.m, packed, c.data(), s.n, Epilogue{}, pool);
                       }});
    }
    set_bf16_path(Bf16Path::Auto);
  } else {
    impls.push_back({std::string("ffvo ") + gemm_kernel_name(wt), peak_for_gemm(packed),
                     [&] { linear(a.data(), s.k, s.m, packed, c.data(), s.n, Epilogue{}, pool); }});
  }
  // The reference libraries: against the peak of ffvo's fastest kernel for this type (int8 on
  // AVX2: the vpmaddubsw loop, the instruction oneDNN's AVX2 int8 GEMM also runs).
  [[maybe_unused]] const PeakKind lib_peak = peak_for_gemm(type == Type::Int8 ? narrowed : packed);
#if FFVO_HAVE_DNNL
  std::unique_ptr<DnnlGemm> dnnl_gemm;
  try {
    const void* asrc = type == Type::F32 ? static_cast<const void*>(a.data())
                       : type == Type::Bf16 ? static_cast<const void*>(a16.data())
                                            : static_cast<const void*>(q.data());
    // oneDNN wants a dense [M][K] u8 source.
    static std::vector<uint8_t> qdense;
    if (type == Type::Int8) {
      qdense.resize(size_t(s.m * s.k));
      for (int64_t i = 0; i < s.m; ++i) std::memcpy(&qdense[size_t(i * s.k)], &q[size_t(i * qld)], size_t(s.k));
      asrc = qdense.data();
    }
    dnnl_gemm.reset(new DnnlGemm(type, s, asrc, wsrc));
    impls.push_back({"oneDNN " + dnnl_gemm->impl, lib_peak, [&] { dnnl_gemm->run(); }});
  } catch (const std::exception& e) {
    std::printf("<!-- oneDNN %s unavailable: %s -->\n", type_name(type), e.what());
  }
#endif
#if FFVO_HAVE_BLAS
  if (type == Type::F32) {
    impls.push_back({std::string("OpenBLAS sgemm (") + openblas_core_name() + ")", lib_peak, [&] {
                       cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, int(s.m), int(s.n), int(s.k), 1.0f,
                                   a.data(), int(s.k), w32.data(), int(s.k), 0.0f, c.data(), int(s.n));
                     }});
  }
#endif
  // The peak is re-measured right before and right after every timed call, because the
  // host's share of the core changes within seconds; each call is scored against the mean of
  // its two neighbouring peaks.
  const double ops = 2.0 * double(s.m) * double(s.n) * double(s.k);
  for (int r = 0; r < reps; ++r)
    for (Impl& im : impls) {
      const double before = measure_peak(im.peak, threads, 0.05);
      const double t = time_per_call(im.run, seconds);
      const double pk = 0.5 * (before + measure_peak(im.peak, threads, 0.05));
      im.peaks.push_back(pk);
      im.seconds.push_back(t);
      im.of_peak.push_back(ops / t * 1e-9 / pk);
    }
  for (const Impl& im : impls) {
    const Stats st = stats_of(im.seconds), pct = stats_of(im.of_peak), ps = stats_of(im.peaks);
    const double best = ops / st.min * 1e-9, med = ops / st.median * 1e-9;
    std::printf("| %lldx%lldx%lld | %d | %s | %s | %.0f / %.0f | %.0f %% | %.0f | %s |\n", (long long)s.m,
                (long long)s.n, (long long)s.k, threads, type_name(type), im.name.c_str(), best, med,
                100.0 * pct.median, ps.median, peak_kind_name(im.peak));
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> threads = {1, 2};
  int reps = 3;
  double seconds = 0.3;
  std::vector<Type> types = {Type::F32, Type::Bf16, Type::Int8};
  std::vector<Shape> shapes = {{412, 3072, 1024}, {412, 1024, 1024}, {412, 4096, 1024}, {412, 1024, 4096},
                               {8240, 1024, 1024}};
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string f = argv[i], v = argv[i + 1];
    if (f == "--threads") {
      threads.clear();
      for (auto& x : split(v, ',')) threads.push_back(std::atoi(x.c_str()));
    } else if (f == "--reps") {
      reps = std::atoi(v.c_str());
    } else if (f == "--seconds") {
      seconds = std::atof(v.c_str());
    } else if (f == "--types") {
      types.clear();
      for (auto& x : split(v, ','))
        types.push_back(x == "f32" ? Type::F32 : x == "bf16" ? Type::Bf16 : Type::Int8);
    } else if (f == "--shapes") {
      shapes.clear();
      for (auto& x : split(v, ',')) {
        auto d = split(x, 'x');
        if (d.size() == 3) shapes.push_back({std::atoll(d[0].c_str()), std::atoll(d[1].c_str()), std::atoll(d[2].c_str())});
      }
    } else {
      std::fprintf(stderr, "unknown flag %s\n", f.c_str());
      return 2;
    }
  }
  std::printf("# bench_gemm: cpu %s, isa %s, reps %d, >= %.2f s per repetition\n", cpu_features().brand.c_str(),
              isa_name(active_isa()), reps, seconds);
  std::printf("| M×N×K | threads | type | implementation | min / median G(FL)OP/s | median %% of peak | median peak | peak loop |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (int th : threads) {
    ThreadPool pool(th);
    set_library_threads(th);
    for (const Shape& s : shapes)
      for (Type t : types) bench_block(t, s, &pool, th, reps, seconds);
  }
  return 0;
}
