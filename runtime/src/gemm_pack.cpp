// Packing W[N][K] (nn.Linear layout) into self-contained 64-column panels (layout in gemm.h),
// and zero-copy views of panels packed earlier (a weight blob).
#include <cstdlib>
#include <cstring>
#include <string>

#include "ffvo/runtime/error.h"
#include "gemm_kernels.h"

namespace ffvo {

using namespace gemm_detail;

const char* weight_type_name(WeightType t) {
  switch (t) {
    case WeightType::F32: return "f32";
    case WeightType::F16: return "f16";
    case WeightType::BF16: return "bf16";
    case WeightType::S8: return "s8";
  }
  return "?";
}

const char* packed_layout_tag(WeightType t, Isa) {
  switch (t) {
    case WeightType::F32: return "PACK_F32_NR64_V1";
    case WeightType::F16: return "PACK_F16_NR64_V1";
    case WeightType::BF16: return "PACK_BF16_NR64_K2_V1";
    case WeightType::S8: return "PACK_S8_NR64_K4_V1";
  }
  return "?";
}

namespace {

size_t panel_bytes_for(WeightType t, int64_t k) {
  switch (t) {
    case WeightType::F32: return kFloatWeightOff + size_t(k) * kPanelN * 4;
    case WeightType::F16: return kFloatWeightOff + size_t(k) * kPanelN * 2;
    case WeightType::BF16: return kFloatWeightOff + size_t(k_pad2(k)) * kPanelN * 2;
    case WeightType::S8: return kS8WeightOff + size_t(k_pad4(k)) * kPanelN;
  }
  return 0;
}

void check_shape(WeightType t, int64_t n, int64_t k, const std::string& what) {
  if (n <= 0 || k <= 0)
    throw Error(what + ": linear layer needs N > 0 and K > 0, got N=" + std::to_string(n) +
                " K=" + std::to_string(k));
  // 255 * 128 * K must stay below 2^31 for the int32 accumulators.
  if (t == WeightType::S8 && k > 65536)
    throw Error(what + ": s8 linear layer with K=" + std::to_string(k) +
                " could overflow its int32 accumulators (K <= 65536)");
  if (int(t) > int(WeightType::S8)) throw Error(what + ": unknown weight type");
}

// One panel: columns n0 .. n0+64 of W (rows of the [N][K] input).
void pack_panel(WeightType t, const void* w, int64_t n, int64_t k, const float* w_scale,
                const float* bias, int64_t p, uint8_t* dst, size_t panel_bytes) {
  std::memset(dst, 0, panel_bytes);
  const int64_t n0 = p * kPanelN;
  const int64_t cols = n - n0 < kPanelN ? n - n0 : kPanelN;
  if (t == WeightType::S8) {
    int32_t* colsum = reinterpret_cast<int32_t*>(dst + kS8ColsumOff);
    float* sc = reinterpret_cast<float*>(dst + kS8ScaleOff);
    float* bi = reinterpret_cast<float*>(dst + kS8BiasOff);
    int8_t* wd = reinterpret_cast<int8_t*>(dst + kS8WeightOff);
    for (int64_t j = 0; j < cols; ++j) {
      const int8_t* row = static_cast<const int8_t*>(w) + (n0 + j) * k;
      int32_t s = 0;
      for (int64_t i = 0; i < k; ++i) {
        s += row[i];
        wd[(i >> 2) * kPanelN * 4 + j * 4 + (i & 3)] = row[i];
      }
      colsum[j] = s;
      sc[j] = w_scale[n0 + j];
      bi[j] = bias ? bias[n0 + j] : 0.0f;
    }
    return;
  }
  float* bi = reinterpret_cast<float*>(dst + kFloatBiasOff);
  for (int64_t j = 0; j < cols; ++j) bi[j] = bias ? bias[n0 + j] : 0.0f;
  uint8_t* wd = dst + kFloatWeightOff;
  for (int64_t j = 0; j < cols; ++j) {
    if (t == WeightType::F32) {
      const float* row = static_cast<const float*>(w) + (n0 + j) * k;
      float* o = reinterpret_cast<float*>(wd);
      for (int64_t i = 0; i < k; ++i) o[i * kPanelN + j] = row[i];
    } else if (t == WeightType::F16) {
      const uint16_t* row = static_cast<const uint16_t*>(w) + (n0 + j) * k;
      uint16_t* o = reinterpret_cast<uint16_t*>(wd);
      for (int64_t i = 0; i < k; ++i) o[i * kPanelN + j] = row[i];
    } else {  // BF16 pairs: (k, j) at [k/2][j][k%2]
      const uint16_t* row = static_cast<const uint16_t*>(w) + (n0 + j) * k;
      uint16_t* o = reinterpret_cast<uint16_t*>(wd);
      for (int64_t i = 0; i < k; ++i) o[(i >> 1) * kPanelN * 2 + j * 2 + (i & 1)] = row[i];
    }
  }
}

// Max |q| of each of a packed S8 panel's 64 columns.
void panel_col_maxabs(const uint8_t* pan, int64_t k, int32_t* maxabs) {
  const int8_t* wd = reinterpret_cast<const int8_t*>(pan + kS8WeightOff);
  for (int j = 0; j < kPanelN; ++j) maxabs[j] = 0;
  const int64_t groups = k_pad4(k) / 4;
  for (int64_t q = 0; q < groups; ++q) {
    const int8_t* g = wd + q * kPanelN * 4;
    for (int j = 0; j < kPanelN; ++j) {
      for (int i = 0; i < 4; ++i) {
        const int32_t v = g[j * 4 + i] < 0 ? -int32_t(g[j * 4 + i]) : int32_t(g[j * 4 + i]);
        if (v > maxabs[j]) maxabs[j] = v;
      }
    }
  }
}

constexpr int32_t kNarrowMax = 64;  // 2 · 255 · 64 = 32640 <= INT16_MAX

bool s8_panels_narrow(const uint8_t* data, int64_t panels, size_t panel_bytes, int64_t k) {
  for (int64_t p = 0; p < panels; ++p) {
    // Whole-panel OR of |q| > 64 bytes first (fast, vectorisable), columns only to confirm.
    const int8_t* wd = reinterpret_cast<const int8_t*>(data + size_t(p) * panel_bytes + kS8WeightOff);
    const int64_t bytes = k_pad4(k) * kPanelN;
    int wide = 0;
    for (int64_t i = 0; i < bytes; ++i) wide |= (wd[i] > kNarrowMax) | (wd[i] < -kNarrowMax);
    if (wide) return false;
  }
  return true;
}

}  // namespace

size_t packed_linear_bytes(WeightType t, int64_t n, int64_t k) {
  check_shape(t, n, k, "packed_linear_bytes");
  return size_t((n + kPanelN - 1) / kPanelN) * panel_bytes_for(t, k);
}

void PackedLinear::FreeAligned::operator()(uint8_t* p) const { std::free(p); }

void pack_linear_into(void* dst, size_t dst_bytes, WeightType t, const void* w, int64_t n,
                      int64_t k, const float* w_scale, const float* bias, ThreadPool* pool) {
  check_shape(t, n, k, "pack_linear");
  if (!w) throw Error("pack_linear: weight pointer is null");
  if (t == WeightType::S8 && !w_scale) throw Error("pack_linear: s8 weights need w_scale[N]");
  const size_t need = packed_linear_bytes(t, n, k);
  if (!dst || dst_bytes < need)
    throw Error("pack_linear: destination holds " + std::to_string(dst_bytes) + " bytes, need " +
                std::to_string(need));
  if (reinterpret_cast<uintptr_t>(dst) % kPackAlign)
    throw Error("pack_linear: destination is not 64-byte aligned");
  const size_t pb = panel_bytes_for(t, k);
  const int64_t panels = (n + kPanelN - 1) / kPanelN;
  uint8_t* d = static_cast<uint8_t*>(dst);
  parallel_for(pool, panels, [&](int64_t p, int) {
    pack_panel(t, w, n, k, w_scale, bias, p, d + size_t(p) * pb, pb);
  });
}

PackedLinear pack_linear(WeightType t, const void* w, int64_t n, int64_t k, const float* w_scale,
                         const float* bias, ThreadPool* pool) {
  const size_t bytes = packed_linear_bytes(t, n, k);
  void* mem = std::aligned_alloc(kPackAlign, (bytes + kPackAlign - 1) / kPackAlign * kPackAlign);
  if (!mem) throw Error("pack_linear: cannot allocate " + std::to_string(bytes) + " bytes");
  PackedLinear out;
  out.owner_.reset(static_cast<uint8_t*>(mem));
  pack_linear_into(mem, bytes, t, w, n, k, w_scale, bias, pool);
  out.type_ = t;
  out.n_ = n;
  out.k_ = k;
  out.panel_bytes_ = panel_bytes_for(t, k);
  out.bytes_ = bytes;
  out.data_ = out.owner_.get();
  if (t == WeightType::S8) out.s8_narrow_ = s8_panels_narrow(out.data_, out.n_panels(), out.panel_bytes_, k);
  return out;
}

PackedLinear view_packed_linear(WeightType t, int64_t n, int64_t k, const void* data, size_t bytes,
                                const std::string& tag, const std::string& what) {
  check_shape(t, n, k, what);
  const char* want = packed_layout_tag(t);
  if (tag != want)
    throw Error(what + ": packed layout " + tag + " does not match this build's " + want +
                " for " + weight_type_name(t) + " weights");
  const size_t need = packed_linear_bytes(t, n, k);
  if (bytes != need)
    throw Error(what + ": packed " + weight_type_name(t) + " [" + std::to_string(n) + "x" +
                std::to_string(k) + "] needs " + std::to_string(need) + " bytes, has " +
                std::to_string(bytes));
  if (!data || reinterpret_cast<uintptr_t>(data) % kPackAlign)
    throw Error(what + ": packed data is not 64-byte aligned");
  PackedLinear out;
  out.type_ = t;
  out.n_ = n;
  out.k_ = k;
  out.panel_bytes_ = panel_bytes_for(t, k);
  out.bytes_ = bytes;
  out.data_ = static_cast<const uint8_t*>(data);
  if (t == WeightType::S8) out.s8_narrow_ = s8_panels_narrow(out.data_, out.n_panels(), out.panel_bytes_, k);
  return out;
}

PackedLinear narrow_s8_weights(const PackedLinear& w, ThreadPool* pool) {
  if (w.empty() || w.type() != WeightType::S8)
    throw Error("narrow_s8_weights: the layer is not a packed s8 layer");
  void* mem = std::aligned_alloc(kPackAlign, (w.bytes() + kPackAlign - 1) / kPackAlign * kPackAlign);
  if (!mem) throw Error("narrow_s8_weights: cannot allocate " + std::to_string(w.bytes()) + " bytes");
  PackedLinear out;
  out.owner_.reset(static_cast<uint8_t*>(mem));
  out.type_ = w.type_;
  out.n_ = w.n_;
  out.k_ = w.k_;
  out.panel_bytes_ = w.panel_bytes_;
  out.bytes_ = w.bytes_;
  out.data_ = out.owner_.get();
  out.s8_narrow_ = true;
  std::memcpy(out.owner_.get(), w.data(), w.bytes());
  if (w.s8_narrow()) return out;
  const int64_t k = w.k(), groups = k_pad4(k) / 4;
  parallel_for(pool, w.n_panels(), [&](int64_t p, int) {
    uint8_t* pan = out.owner_.get() + size_t(p) * out.panel_bytes_;
    int32_t maxabs[kPanelN];
    panel_col_maxabs(pan, k, maxabs);
    int32_t* colsum = reinterpret_cast<int32_t*>(pan + kS8ColsumOff);
    float* sc = reinterpret_cast<float*>(pan + kS8ScaleOff);
    int8_t* wd = reinterpret_cast<int8_t*>(pan + kS8WeightOff);
    for (int j = 0; j < kPanelN; ++j) {
      if (maxabs[j] <= kNarrowMax) continue;
      int32_t s = 0;
      for (int64_t q = 0; q < groups; ++q) {
        for (int i = 0; i < 4; ++i) {
          int8_t& v = wd[q * kPanelN * 4 + j * 4 + i];
          // rint(v / 2), half to even: |v| <= 128 gives |v'| <= 64.
          const int32_t h = v >> 1;  // floor(v / 2)
          const int32_t r = (v & 1) ? (h & 1 ? h + 1 : h) : h;
          v = int8_t(r);
          s += r;
        }
      }
      colsum[j] = s;
      sc[j] *= 2.0f;
    }
  });
  return out;
}

}  // namespace ffvo
