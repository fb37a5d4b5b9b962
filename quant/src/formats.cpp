// f32 <-> f16 / bf16 arrays with the scalar rules of ffvo/runtime/half.h.
#include "ffvo/quant/formats.h"

#include <cstring>
#include <string>

#include "ffvo/runtime/error.h"
#include "ffvo/runtime/half.h"

namespace ffvo::quant {

void f32_to_f16(const float* src, uint16_t* dst, size_t n) {
  for (size_t i = 0; i < n; ++i) dst[i] = ffvo::f32_to_f16(src[i]);
}

void f16_to_f32(const uint16_t* src, float* dst, size_t n) {
  for (size_t i = 0; i < n; ++i) dst[i] = ffvo::f16_to_f32(src[i]);
}

void f32_to_bf16(const float* src, uint16_t* dst, size_t n) {
  for (size_t i = 0; i < n; ++i) dst[i] = ffvo::f32_to_bf16(src[i]);
}

void bf16_to_f32(const uint16_t* src, float* dst, size_t n) {
  for (size_t i = 0; i < n; ++i) dst[i] = ffvo::bf16_to_f32(src[i]);
}

std::vector<uint16_t> to_f16(const std::vector<float>& v) {
  std::vector<uint16_t> out(v.size());
  f32_to_f16(v.data(), out.data(), v.size());
  return out;
}

std::vector<uint16_t> to_bf16(const std::vector<float>& v) {
  std::vector<uint16_t> out(v.size());
  f32_to_bf16(v.data(), out.data(), v.size());
  return out;
}

void widen_to_f32(DType dt, const void* src, float* dst, size_t n, const char* what) {
  switch (dt) {
    case DType::F32: {
      const auto* s = static_cast<const uint8_t*>(src);  // may be unaligned in a mapping
      for (size_t i = 0; i < n; ++i) std::memcpy(dst + i, s + 4 * i, 4);
      return;
    }
    case DType::F16:
    case DType::BF16: {
      const auto* s = static_cast<const uint8_t*>(src);
      for (size_t i = 0; i < n; ++i) {
        uint16_t h = uint16_t(s[2 * i] | (s[2 * i + 1] << 8));
        dst[i] = dt == DType::F16 ? ffvo::f16_to_f32(h) : ffvo::bf16_to_f32(h);
      }
      return;
    }
    default:
      throw Error(std::string(what) + ": dtype " + dtype_name(dt) +
                  " cannot be widened to f32 (f32, f16 or bf16 expected)");
  }
}

}  // namespace ffvo::quant
