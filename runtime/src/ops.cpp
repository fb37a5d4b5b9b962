// Argument checks and threading for the row kernels of ops.h. Rows are split into fixed
// chunks (independent of the thread count) and every row is computed by the same kernel code
// whichever thread takes it, so results are bitwise equal at any thread count.
#include "ffvo/runtime/ops.h"

#include <algorithm>
#include <string>
#include <vector>

#include "ffvo/runtime/error.h"
#include "ffvo/runtime/thread_pool.h"
#include "vmath_kernels.h"

namespace ffvo {
namespace {

void check_rows(const char* fn, const void* p, int64_t ld, int64_t m, int64_t n) {
  if (m < 0 || n < 0) {
    throw Error(std::string(fn) + ": negative size (m = " + std::to_string(m) +
                ", n = " + std::to_string(n) + ")");
  }
  if (m > 0 && n > 0) {
    if (!p) throw Error(std::string(fn) + ": null buffer for " + std::to_string(m) + " rows");
    if (ld < n) {
      throw Error(std::string(fn) + ": row stride " + std::to_string(ld) +
                  " is shorter than the row (" + std::to_string(n) + ")");
    }
  }
}

// Rows per task: about 64 K elements, at least one row.
int64_t rows_per_task(int64_t n) { return std::max<int64_t>(1, (int64_t(1) << 16) / std::max<int64_t>(n, 1)); }

template <class F>
void for_row_chunks(ThreadPool* pool, int64_t m, int64_t n, F&& f) {
  const int64_t rpt = rows_per_task(n);
  const int64_t tasks = (m + rpt - 1) / rpt;
  parallel_for(pool, tasks, [&](int64_t t, int thread) {
    const int64_t r0 = t * rpt, r1 = std::min(m, r0 + rpt);
    f(r0, r1, thread);
  });
}

void check_quant_out(const char* fn, QuantizedRows* out, int64_t m, int64_t n) {
  if (!out) throw Error(std::string(fn) + ": null output");
  const int64_t kp = quant_k_padded(n);
  if (out->ld < kp) {
    throw Error(std::string(fn) + ": output row stride " + std::to_string(out->ld) +
                " < k_padded " + std::to_string(kp) + " (k = " + std::to_string(n) + ")");
  }
  if (m > 0 && (!out->q || !out->scale || !out->zero)) {
    throw Error(std::string(fn) + ": output buffers not allocated");
  }
  out->m = m;
  out->k = n;
  out->k_padded = kp;
}

}  // namespace

void layer_norm_rows(const float* x, int64_t ldx, float* y, int64_t ldy, int64_t m, int64_t n,
                     const float* gamma, const float* beta, float eps, ThreadPool* pool) {
  check_rows("layer_norm_rows(x)", x, ldx, m, n);
  check_rows("layer_norm_rows(y)", y, ldy, m, n);
  if (m == 0 || n == 0) return;
  if (x == y && ldx != ldy) throw Error("layer_norm_rows: in place needs ldx == ldy");
  const kern::RowKernels& k = kern::row_kernels();
  for_row_chunks(pool, m, n, [&](int64_t r0, int64_t r1, int) {
    for (int64_t r = r0; r < r1; ++r) k.layer_norm(x + r * ldx, y + r * ldy, n, gamma, beta, eps);
  });
}

void head_layer_norm_inplace(float* x, int64_t ldx, int64_t m, int heads, int head_dim,
                             const float* gamma, const float* beta, float eps,
                             ThreadPool* pool) {
  if (heads <= 0 || head_dim <= 0) {
    throw Error("head_layer_norm_inplace: heads (" + std::to_string(heads) + ") and head_dim (" +
                std::to_string(head_dim) + ") must be positive");
  }
  const int64_t n = int64_t(heads) * head_dim;
  check_rows("head_layer_norm_inplace", x, ldx, m, n);
  if (m == 0) return;
  const kern::RowKernels& k = kern::row_kernels();
  for_row_chunks(pool, m, n, [&](int64_t r0, int64_t r1, int) {
    for (int64_t r = r0; r < r1; ++r) {
      for (int h = 0; h < heads; ++h) {
        float* p = x + r * ldx + int64_t(h) * head_dim;
        k.layer_norm(p, p, head_dim, gamma, beta, eps);
      }
    }
  });
}

void layer_norm_quantize_rows(const float* x, int64_t ldx, int64_t m, int64_t n,
                              const float* gamma, const float* beta, float eps,
                              QuantizedRows* out, ThreadPool* pool) {
  check_rows("layer_norm_quantize_rows", x, ldx, m, n);
  check_quant_out("layer_norm_quantize_rows", out, m, n);
  if (m == 0) return;
  if (n == 0) throw Error("layer_norm_quantize_rows: rows of length 0");
  const kern::RowKernels& k = kern::row_kernels();
  const int n_threads = pool ? std::max(1, pool->n_threads()) : 1;
  std::vector<float> tmp(size_t(n_threads) * size_t(n));
  for_row_chunks(pool, m, n, [&](int64_t r0, int64_t r1, int thread) {
    float* t = tmp.data() + size_t(thread) * size_t(n);
    for (int64_t r = r0; r < r1; ++r) {
      k.layer_norm_quantize(x + r * ldx, n, out->k_padded, gamma, beta, eps, t,
                            out->q + r * out->ld, out->scale + r, out->zero + r);
    }
  });
}

void quantize_rows_ops(const float* x, int64_t ldx, int64_t m, int64_t n, QuantizedRows* out,
                       ThreadPool* pool) {
  check_rows("quantize_rows_ops", x, ldx, m, n);
  check_quant_out("quantize_rows_ops", out, m, n);
  if (m == 0) return;
  const kern::RowKernels& k = kern::row_kernels();
  for_row_chunks(pool, m, n, [&](int64_t r0, int64_t r1, int) {
    for (int64_t r = r0; r < r1; ++r) {
      k.quantize(x + r * ldx, n, out->k_padded, out->q + r * out->ld, out->scale + r,
                 out->zero + r);
    }
  });
}

void gelu_rows(float* x, int64_t ldx, int64_t m, int64_t n, ThreadPool* pool) {
  check_rows("gelu_rows", x, ldx, m, n);
  if (m == 0 || n == 0) return;
  const kern::RowKernels& k = kern::row_kernels();
  if (ldx == n) {  // contiguous: split the flat array, not rows (one long row is common)
    const int64_t total = m * n, chunk = int64_t(1) << 14;
    parallel_for(pool, (total + chunk - 1) / chunk, [&](int64_t t, int) {
      k.gelu(x + t * chunk, std::min(chunk, total - t * chunk));
    });
    return;
  }
  for_row_chunks(pool, m, n, [&](int64_t r0, int64_t r1, int) {
    for (int64_t r = r0; r < r1; ++r) k.gelu(x + r * ldx, n);
  });
}

void relu_rows(float* x, int64_t ldx, int64_t m, int64_t n, ThreadPool* pool) {
  check_rows("relu_rows", x, ldx, m, n);
  if (m == 0 || n == 0) return;
  const kern::RowKernels& k = kern::row_kernels();
  for_row_chunks(pool, m, n, [&](int64_t r0, int64_t r1, int) {
    for (int64_t r = r0; r < r1; ++r) k.relu(x + r * ldx, n);
  });
}

void softmax_rows(float* x, int64_t ldx, int64_t m, int64_t n, ThreadPool* pool) {
  check_rows("softmax_rows", x, ldx, m, n);
  if (m == 0) return;
  if (n == 0) throw Error("softmax_rows: rows of length 0");
  const kern::RowKernels& k = kern::row_kernels();
  for_row_chunks(pool, m, n, [&](int64_t r0, int64_t r1, int) {
    for (int64_t r = r0; r < r1; ++r) k.softmax(x + r * ldx, n);
  });
}

void add_scaled_rows(float* y, int64_t ldy, const float* x, int64_t ldx, int64_t m, int64_t n,
                     const float* gamma, ThreadPool* pool) {
  check_rows("add_scaled_rows(y)", y, ldy, m, n);
  check_rows("add_scaled_rows(x)", x, ldx, m, n);
  if (m == 0 || n == 0) return;
  const kern::RowKernels& k = kern::row_kernels();
  for_row_chunks(pool, m, n, [&](int64_t r0, int64_t r1, int) {
    for (int64_t r = r0; r < r1; ++r) k.add_scaled(y + r * ldy, x + r * ldx, n, gamma);
  });
}

void add_row_bias(float* y, int64_t ldy, int64_t m, int64_t n, const float* b, ThreadPool* pool) {
  check_rows("add_row_bias", y, ldy, m, n);
  if (m == 0 || n == 0) return;
  if (!b) throw Error("add_row_bias: null bias");
  const kern::RowKernels& k = kern::row_kernels();
  for_row_chunks(pool, m, n, [&](int64_t r0, int64_t r1, int) {
    for (int64_t r = r0; r < r1; ++r) k.add(y + r * ldy, b, y + r * ldy, n);
  });
}

void add(const float* a, const float* b, float* y, int64_t n) {
  if (n < 0) throw Error("add: negative size");
  if (n == 0) return;
  if (!a || !b || !y) throw Error("add: null buffer");
  kern::row_kernels().add(a, b, y, n);
}

void scale(float* x, int64_t n, float s) {
  if (n < 0) throw Error("scale: negative size");
  if (n > 0 && !x) throw Error("scale: null buffer");
  for (int64_t j = 0; j < n; ++j) x[j] *= s;  // trivially vectorised by the compiler
}

}  // namespace ffvo
