// Array conversions between f32 and the 16-bit storage formats (round to nearest even, NaN
// kept NaN), plus widening of any float blob/safetensors dtype to f32. Scalar rules are those
// of ffvo/runtime/half.h, so the converter, the runtime and the tests agree bit for bit.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ffvo/runtime/tensor.h"

namespace ffvo::quant {

void f32_to_f16(const float* src, uint16_t* dst, size_t n);
void f16_to_f32(const uint16_t* src, float* dst, size_t n);
void f32_to_bf16(const float* src, uint16_t* dst, size_t n);
void bf16_to_f32(const uint16_t* src, float* dst, size_t n);  // exact (16-bit left shift)

std::vector<uint16_t> to_f16(const std::vector<float>& v);
std::vector<uint16_t> to_bf16(const std::vector<float>& v);

// f32 / f16 / bf16 data -> f32. Throws ffvo::Error naming `what` for other dtypes.
void widen_to_f32(DType dt, const void* src, float* dst, size_t n, const char* what);

}  // namespace ffvo::quant
