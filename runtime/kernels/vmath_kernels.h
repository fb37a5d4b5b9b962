// Internal: the per-row kernels behind ops.h, one table per ISA level. The public functions in
// runtime/src/ops*.cpp check arguments, split rows over threads and call these. Tests call the
// generic table as the scalar reference for the optimised ones.
#pragma once
#include <cstdint>

namespace ffvo {
namespace kern {

struct RowKernels {
  const char* name;
  // y = LayerNorm(x) over n values; y may equal x.
  void (*layer_norm)(const float* x, float* y, int64_t n, const float* gamma, const float* beta,
                     float eps);
  // Per-token u8 quantization of n values (rule in ops.h), columns n..k_padded-1 get q = zero.
  void (*quantize)(const float* x, int64_t n, int64_t k_padded, uint8_t* q, float* scale,
                   int32_t* zero);
  // LayerNorm into tmp (n floats of scratch), then quantize tmp.
  void (*layer_norm_quantize)(const float* x, int64_t n, int64_t k_padded, const float* gamma,
                              const float* beta, float eps, float* tmp, uint8_t* q, float* scale,
                              int32_t* zero);
  void (*gelu)(float* x, int64_t n);
  void (*relu)(float* x, int64_t n);
  void (*softmax)(float* x, int64_t n);
  // y += x * gamma (gamma null: 1).
  void (*add_scaled)(float* y, const float* x, int64_t n, const float* gamma);
  // y = a + b.
  void (*add)(const float* a, const float* b, float* y, int64_t n);
};

extern const RowKernels kRowKernelsGeneric;

#if defined(__x86_64__) || defined(_M_X64)
// AVX2 + FMA rows (ln_avx2.cpp, gelu_avx2.cpp, softmax_avx2.cpp); the table is assembled in
// runtime/src/ops_dispatch.cpp.
void layer_norm_avx2(const float* x, float* y, int64_t n, const float* gamma, const float* beta,
                     float eps);
void quantize_avx2(const float* x, int64_t n, int64_t k_padded, uint8_t* q, float* scale,
                   int32_t* zero);
void layer_norm_quantize_avx2(const float* x, int64_t n, int64_t k_padded, const float* gamma,
                              const float* beta, float eps, float* tmp, uint8_t* q, float* scale,
                              int32_t* zero);
void gelu_avx2(float* x, int64_t n);
void relu_avx2(float* x, int64_t n);
void softmax_avx2(float* x, int64_t n);
void add_scaled_avx2(float* y, const float* x, int64_t n, const float* gamma);
void add_avx2(const float* a, const float* b, float* y, int64_t n);

// AVX-512 rows (ln_avx512.cpp, gelu_avx512.cpp, softmax_avx512.cpp); the table is assembled in
// runtime/src/ops_dispatch.cpp.
void layer_norm_avx512(const float* x, float* y, int64_t n, const float* gamma, const float* beta,
                       float eps);
void quantize_avx512(const float* x, int64_t n, int64_t k_padded, uint8_t* q, float* scale,
                     int32_t* zero);
void layer_norm_quantize_avx512(const float* x, int64_t n, int64_t k_padded, const float* gamma,
                                const float* beta, float eps, float* tmp, uint8_t* q,
                                float* scale, int32_t* zero);
void gelu_avx512(float* x, int64_t n);
void relu_avx512(float* x, int64_t n);
void softmax_avx512(float* x, int64_t n);
void add_scaled_avx512(float* y, const float* x, int64_t n, const float* gamma);
void add_avx512(const float* a, const float* b, float* y, int64_t n);
#endif

// The table for the active ISA level (FFVO_MAX_ISA honoured).
const RowKernels& row_kernels();

// Shared scalar piece of the quantization rule (ops.h), so every level computes scale, its
// reciprocal and the zero point alike.
void quant_params(float lo, float hi, float* scale, float* inv, int32_t* zero);

}  // namespace kern
}  // namespace ffvo
