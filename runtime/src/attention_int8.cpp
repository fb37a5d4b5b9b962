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
  for (int c = 0; c < n; ++c) {
    const float r = std::nearbyint(x[c] * inv);
    out[c] = int8_t(std::min(127.0f, std::max(-127.0f, r)));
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
  parallel_for(pool, int64_t(bh), [&](int64_t t, int) {
    const int64_t b = t / heads_;
    const int h = int(t % heads_);
    const float* q = a.q + b * a.batch_q + int64_t(h) * hd_;
    const float* k = a.k + b * a.batch_k + int64_t(h) * hd_;
    for (int64_t i = 0; i < n_q_; ++i) {
      const size_t r = size_t(t) * size_t(n_q_) + size_t(i);
      q_s_[r] = quantize_row(q + i * a.ld_q, hd_, &q_[r * size_t(hd_)]);
    }
    std::vector<float> mean(size_t(hd_), 0.0f), row(static_cast<size_t>(hd_));
    for (int64_t j = 0; j < n_kv_; ++j) {
      for (int c = 0; c < hd_; ++c) mean[size_t(c)] += k[j * a.ld_k + c];
    }
    for (float& m : mean) m /= float(n_kv_);
    for (int64_t j = 0; j < n_kv_; ++j) {
      for (int c = 0; c < hd_; ++c) row[size_t(c)] = k[j * a.ld_k + c] - mean[size_t(c)];
      const size_t r = size_t(t) * size_t(n_kv_) + size_t(j);
      k_s_[r] = quantize_row(row.data(), hd_, &k_[r * size_t(hd_)]);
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
