// Per-output-channel symmetric int8 weight quantization (spec/runtime.md 3.3): for a weight
// W[rows = out][cols = in], row r gets scale[r] = max_j |W[r][j]| / 127 (f32 division) and
// q[r][j] = clamp(rint(W[r][j] / scale[r]), -127, 127), rounding half to even. -128 is never
// produced, so the range is symmetric and -q never overflows. An all-zero row gets scale 1
// (its q are all 0) so no consumer ever divides by zero; so does a row whose max|w| is below
// kMinQuantizableMaxAbs = 127 * FLT_MIN (~1.5e-36), where the scale would be subnormal. The Python converter must use the
// same f32 formula (numpy: np.float32 max / np.float32(127), np.rint(w / s)).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace ffvo::quant {

constexpr float kMinQuantizableMaxAbs = 127.0f * 1.17549435e-38f;  // 127 * FLT_MIN

struct Int8Weights {
  int64_t rows = 0, cols = 0;
  std::vector<int8_t> q;     // [rows][cols], row-major
  std::vector<float> scale;  // [rows]
};

// Throws ffvo::Error "tensor '<name>': row R has a non-finite weight" (NaN/inf cannot be
// represented and would poison a whole output channel).
Int8Weights quantize_per_channel_s8(const std::string& name, const float* w, int64_t rows,
                                    int64_t cols);
// The same into caller buffers (q: rows*cols, scale: rows).
void quantize_per_channel_s8(const std::string& name, const float* w, int64_t rows, int64_t cols,
                             int8_t* q, float* scale);

// out[r][j] = q[r][j] * scale[r]
void dequantize_per_channel_s8(const int8_t* q, const float* scale, int64_t rows, int64_t cols,
                               float* out);
std::vector<float> dequantize(const Int8Weights& w);

}  // namespace ffvo::quant
