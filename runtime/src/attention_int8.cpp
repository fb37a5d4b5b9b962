// The INT8 attention precision's shared quantization (attention_int8.h).
#include "attention_int8.h"

#include <algorithm>
#include <cmath>

#include "ffvo/runtime/thread_pool.h"

namespace ffvo {
namespace {

// One row of n values to int8 with its scale (the rules of attention_int8.h).
float quantize_row(const float* x, int n, int8_t* out) {
  float amax = 0.0f;
  for (int c = 0; c < n; ++c) amax = std::max(amax, std::fabs(x[c]));
  if (!(amax > 0.0f)) {
    for (int c = 0; c < n; ++c) out[c] = 0;
    return 0.0f;
  }
  const float inv = 127.0f / amax;
  // Round to nearest even by the 1.5 * 2^23 shift (exact for |v| <= 127 in the default
  // rounding mode): std::nearbyint is a libm call per element, 10 % of a 8192-key call.
  constexpr float kShift = 12582912.0f;
  for (int c = 0; c < n; ++c) {
    const float v = std::min(127.0f, std::max(-127.0f, x[c] * inv));
    out[c] = int8_t(int((v + kShift) - kShift));
  }
  return amax / 127.0f;
}

}  // namespace

Int8QueryKeys::Int8QueryKeys(const AttentionArgs& a, ThreadPool* pool)
    : batch_(a.batch), n_q_(a.n_q), n_kv_(a.n_kv), heads_(a.heads), hd_(a.head_dim) {
  const size_t bh = size_t(batch_) * size_t(heads_);
  q_.resize(bh * size_t(n_q_) * size_t(hd_));
  k_.resize(bh * size_t(n_kv_) * size_t(hd_));
  q_s_.resize(bh * size_t(n_q_));
  k_s_.resize(bh * size_t(n_kv_));
  // Per (batch, head): k's mean over its keys (key order, f32: the same on every thread count).
  std::vector<float> mean(bh * size_t(hd_), 0.0f);
  parallel_for(pool, int64_t(bh), [&](int64_t t, int) {
    const float* k = a.k + (t / heads_) * a.batch_k + int64_t(t % heads_) * hd_;
    float* m = &mean[size_t(t) * size_t(hd_)];
    for (int64_t j = 0; j < n_kv_; ++j) {
      for (int c = 0; c < hd_; ++c) m[c] += k[j * a.ld_k + c];
    }
    for (int c = 0; c < hd_; ++c) m[c] /= float(n_kv_);
  });
  // Rows in chunks over all (batch, head) pairs: one head's 8192 rows are too many for one task.
  constexpr int64_t kRows = 256;
  const int64_t q_rows = int64_t(bh) * n_q_, k_rows = int64_t(bh) * n_kv_;
  const int64_t q_tasks = (q_rows + kRows - 1) / kRows, k_tasks = (k_rows + kRows - 1) / kRows;
  parallel_for(pool, q_tasks + k_tasks, [&](int64_t task, int) {
    const bool is_q = task < q_tasks;
    const int64_t n = is_q ? n_q_ : n_kv_, r0 = (is_q ? task : task - q_tasks) * kRows;
    const int64_t r1 = std::min(r0 + kRows, is_q ? q_rows : k_rows);
    std::vector<float> row(static_cast<size_t>(hd_));
    for (int64_t r = r0; r < r1; ++r) {
      const int64_t t = r / n, i = r % n, b = t / heads_;
      const int h = int(t % heads_);
      if (is_q) {
        const float* q = a.q + b * a.batch_q + int64_t(h) * hd_ + i * a.ld_q;
        q_s_[size_t(r)] = quantize_row(q, hd_, &q_[size_t(r) * size_t(hd_)]);
      } else {
        const float* k = a.k + b * a.batch_k + int64_t(h) * hd_ + i * a.ld_k;
        const float* m = &mean[size_t(t) * size_t(hd_)];
        for (int c = 0; c < hd_; ++c) row[size_t(c)] = k[c] - m[c];
        k_s_[size_t(r)] = quantize_row(row.data(), hd_, &k_[size_t(r) * size_t(hd_)]);
      }
    }
  });
}

kern::Int8QkView Int8QueryKeys::view() const {
  kern::Int8QkView v;
  v.q = q_.data();
  v.k = k_.data();
  v.q_scale = q_s_.data();
  v.k_scale = k_s_.data();
  v.n_q = n_q_;
  v.n_kv = n_kv_;
  v.heads = heads_;
  v.head_dim = hd_;
  return v;
}

AttentionArgs Int8QueryKeys::dequantized(const AttentionArgs& a, std::vector<float>* q,
                                         std::vector<float>* k) const {
  const int64_t width = int64_t(heads_) * hd_;
  q->assign(size_t(batch_ * n_q_ * width), 0.0f);
  k->assign(size_t(batch_ * n_kv_ * width), 0.0f);
  for (int64_t b = 0; b < batch_; ++b) {
    for (int h = 0; h < heads_; ++h) {
      const size_t t = size_t(b * heads_ + h);
      for (int64_t i = 0; i < n_q_; ++i) {
        const size_t r = t * size_t(n_q_) + size_t(i);
        float* d = q->data() + (b * n_q_ + i) * width + int64_t(h) * hd_;
        for (int c = 0; c < hd_; ++c) d[c] = q_s_[r] * float(q_[r * size_t(hd_) + size_t(c)]);
      }
      for (int64_t j = 0; j < n_kv_; ++j) {
        const size_t r = t * size_t(n_kv_) + size_t(j);
        float* d = k->data() + (b * n_kv_ + j) * width + int64_t(h) * hd_;
        for (int c = 0; c < hd_; ++c) d[c] = k_s_[r] * float(k_[r * size_t(hd_) + size_t(c)]);
      }
    }
  }
  AttentionArgs d = a;
  d.q = q->data();
  d.k = k->data();
  d.ld_q = d.ld_k = width;
  d.batch_q = n_q_ * width;
  d.batch_k = n_kv_ * width;
  d.precision = AttnPrecision::F32;
  return d;
}

}  // namespace ffvo
