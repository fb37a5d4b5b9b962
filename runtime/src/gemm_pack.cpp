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
  return out;
}

}  // namespace ffvo
