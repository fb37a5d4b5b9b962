// Per-output-channel symmetric int8 quantization; the formula is documented in int8.h and
// must stay identical to the Python converter's.
#include "ffvo/quant/int8.h"

#include <cmath>
#include <string>

#include "ffvo/runtime/error.h"

namespace ffvo::quant {

void quantize_per_channel_s8(const std::string& name, const float* w, int64_t rows, int64_t cols,
                             int8_t* q, float* scale) {
  if (rows < 0 || cols < 0)
    throw Error("tensor '" + name + "': negative shape " + std::to_string(rows) + " x " +
                std::to_string(cols));
  for (int64_t r = 0; r < rows; ++r) {
    const float* row = w + r * cols;
    float max_abs = 0.0f;
    for (int64_t j = 0; j < cols; ++j) {
      if (!std::isfinite(row[j]))
        throw Error("tensor '" + name + "': row " + std::to_string(r) + " has a non-finite weight " +
                    std::to_string(row[j]) + " at column " + std::to_string(j));
      max_abs = std::fmax(max_abs, std::fabs(row[j]));
    }
    // A subnormal scale would lose precision in every consumer (and flush-to-zero modes make it
    // 0), so such rows count as all-zero.
    float s = max_abs >= kMinQuantizableMaxAbs ? max_abs / 127.0f : 1.0f;
    scale[r] = s;
    int8_t* qr = q + r * cols;
    if (max_abs < kMinQuantizableMaxAbs) {
      for (int64_t j = 0; j < cols; ++j) qr[j] = 0;
      continue;
    }
    for (int64_t j = 0; j < cols; ++j) {
      // nearbyint rounds half to even in the default rounding mode (never changed here).
      float v = std::nearbyint(row[j] / s);
      v = std::fmin(127.0f, std::fmax(-127.0f, v));  // |w|/s can exceed 127 by one ulp
      qr[j] = int8_t(v);
    }
  }
}

Int8Weights quantize_per_channel_s8(const std::string& name, const float* w, int64_t rows,
                                    int64_t cols) {
  Int8Weights out;
  if (rows < 0 || cols < 0) {
    quantize_per_channel_s8(name, w, rows, cols, nullptr, nullptr);  // throws
  }
  out.rows = rows;
  out.cols = cols;
  out.q.resize(size_t(rows * cols));
  out.scale.resize(size_t(rows));
  quantize_per_channel_s8(name, w, rows, cols, out.q.data(), out.scale.data());
  return out;
}

void dequantize_per_channel_s8(const int8_t* q, const float* scale, int64_t rows, int64_t cols,
                               float* out) {
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t j = 0; j < cols; ++j) out[r * cols + j] = float(q[r * cols + j]) * scale[r];
}

std::vector<float> dequantize(const Int8Weights& w) {
  std::vector<float> out(size_t(w.rows * w.cols));
  dequantize_per_channel_s8(w.q.data(), w.scale.data(), w.rows, w.cols, out.data());
  return out;
}

}  // namespace ffvo::quant
