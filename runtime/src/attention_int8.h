// Internal: the INT8 attention precision's quantization of q and k (attention.h), done once per
// call in generic code so that the VNNI kernel, the emulation on other ISA levels and the
// reference all see the same integers and scales.
//   k smoothing: kmean[b][h][c] = (sum over all n_kv keys of k[j][c], in key order, f32) / n_kv;
//                k' = k - kmean. q.k' = q.k - q.kmean differs from q.k by a constant per query,
//                which softmax removes (SageAttention's smoothing: the channel bias that all
//                keys share would otherwise take most of each key's int8 range).
//   per-row scales: s = max_c |x_c| / 127, x_q[c] = round-to-nearest-even(x_c * (127 / max)),
//                   an all-zero row has s = 0 and x_q = 0.
//   score(i, j) = s_q[i] * s_k[j] * sum_c q_q[i][c] k_q[j][c]   (the integer sum is exact).
#pragma once
#include <cstdint>
#include <vector>

#include "attn_kernels.h"
#include "ffvo/runtime/attention.h"

namespace ffvo {

class Int8QueryKeys {
 public:
  Int8QueryKeys(const AttentionArgs& a, ThreadPool* pool);
  // Plain pointers for the per-ISA kernel (which may use no std:: containers).
  kern::Int8QkView view() const;
  // Copies of q and k' as their dequantized f32 values (s * x_q), rows of heads*head_dim, and
  // arguments that run attention on them at F32 precision: the emulation and the reference.
  AttentionArgs dequantized(const AttentionArgs& a, std::vector<float>* q,
                            std::vector<float>* k) const;

 private:
  int64_t batch_, n_q_, n_kv_;
  int heads_, hd_;
  std::vector<int8_t> q_, k_;        // [batch][heads][rows][hd]
  std::vector<float> q_s_, k_s_;     // [batch][heads][rows]
};

}  // namespace ffvo
