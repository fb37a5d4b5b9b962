// RoPE tables (built once per token layout) and their in-place application to q/k rows.
// The apply loop is a contiguous multiply-add over each half of a head, which the compiler
// vectorises at every ISA level; it is memory-bound like the other element-wise ops.
#include <algorithm>
#include <cmath>
#include <string>

#include "ffvo/runtime/error.h"
#include "ffvo/runtime/half.h"
#include "ffvo/runtime/ops.h"
#include "ffvo/runtime/thread_pool.h"

namespace ffvo {
namespace {

// omega_k = 1 / base^(2k / dim), in f32 as torch computes it.
float rope_omega(int k, int dim, float base) {
  const float e = float(2 * k) / float(dim);
  return 1.0f / std::pow(base, e);
}

void fill_angles(RopeTable* t, int64_t row, int first, int count, int dim, float base, int32_t pos,
                 bool round_bf16) {
  for (int k = 0; k < count; ++k) {
    float theta = float(pos) * rope_omega(k, dim, base);
    if (round_bf16) theta = bf16_to_f32(f32_to_bf16(theta));
    const size_t i = size_t(row) * size_t(t->n_freq) + size_t(first + k);
    t->cos_t[i] = float(std::cos(double(theta)));
    t->sin_t[i] = float(std::sin(double(theta)));
  }
}

void check_table_args(const char* fn, const void* pos, int64_t rows, int head_dim, int multiple,
                      float base) {
  if (rows < 0) throw Error(std::string(fn) + ": negative row count");
  if (rows > 0 && !pos) throw Error(std::string(fn) + ": null positions");
  if (head_dim <= 0 || head_dim % multiple != 0) {
    throw Error(std::string(fn) + ": head_dim " + std::to_string(head_dim) +
                " must be a positive multiple of " + std::to_string(multiple));
  }
  if (!(base > 1.0f)) throw Error(std::string(fn) + ": base must be > 1");
}

}  // namespace

RopeTable make_rope2d_table(const int32_t* pos_yx, int64_t rows, int head_dim, float base,
                            bool round_angle_bf16) {
  check_table_args("make_rope2d_table", pos_yx, rows, head_dim, 4, base);
  RopeTable t;
  t.head_dim = head_dim;
  t.rows = rows;
  t.n_freq = head_dim / 2;
  t.two_d = true;
  t.cos_t.resize(size_t(rows) * size_t(t.n_freq));
  t.sin_t.resize(t.cos_t.size());
  const int half = head_dim / 2, pairs = head_dim / 4;
  for (int64_t r = 0; r < rows; ++r) {
    fill_angles(&t, r, 0, pairs, half, base, pos_yx[2 * r], round_angle_bf16);          // y
    fill_angles(&t, r, pairs, pairs, half, base, pos_yx[2 * r + 1], round_angle_bf16);  // x
  }
  return t;
}

RopeTable make_rope1d_table(const int32_t* pos, int64_t rows, int head_dim, float base,
                            bool round_angle_bf16) {
  check_table_args("make_rope1d_table", pos, rows, head_dim, 2, base);
  RopeTable t;
  t.head_dim = head_dim;
  t.rows = rows;
  t.n_freq = head_dim / 2;
  t.two_d = false;
  t.cos_t.resize(size_t(rows) * size_t(t.n_freq));
  t.sin_t.resize(t.cos_t.size());
  for (int64_t r = 0; r < rows; ++r) fill_angles(&t, r, 0, t.n_freq, head_dim, base, pos[r], round_angle_bf16);
  return t;
}

void rope_apply_inplace(const RopeTable& table, float* x, int64_t ldx, int64_t rows, int heads,
                        int64_t table_row0, ThreadPool* pool) {
  const int hd = table.head_dim;
  if (hd <= 0) throw Error("rope_apply_inplace: empty RoPE table");
  if (rows < 0 || heads <= 0) throw Error("rope_apply_inplace: bad rows / heads");
  if (table_row0 < 0 || table_row0 + rows > table.rows) {
    throw Error("rope_apply_inplace: rows [" + std::to_string(table_row0) + ", " +
                std::to_string(table_row0 + rows) + ") outside the table's " +
                std::to_string(table.rows) + " rows");
  }
  if (rows == 0) return;
  if (!x) throw Error("rope_apply_inplace: null buffer");
  if (ldx < int64_t(heads) * hd) {
    throw Error("rope_apply_inplace: row stride " + std::to_string(ldx) + " shorter than " +
                std::to_string(heads) + " heads x " + std::to_string(hd));
  }
  const int seg_len = table.two_d ? hd / 2 : hd;  // each segment rotates (k, k + seg_len/2)
  const int n_seg = hd / seg_len, pairs = seg_len / 2;
  const int64_t rpt = 64;
  parallel_for(pool, (rows + rpt - 1) / rpt, [&](int64_t t, int) {
    const int64_t r1 = std::min(rows, (t + 1) * rpt);
    for (int64_t r = t * rpt; r < r1; ++r) {
      const float* c = table.cos_t.data() + size_t(table_row0 + r) * size_t(table.n_freq);
      const float* s = table.sin_t.data() + size_t(table_row0 + r) * size_t(table.n_freq);
      for (int h = 0; h < heads; ++h) {
        for (int g = 0; g < n_seg; ++g) {
          float* v = x + r * ldx + int64_t(h) * hd + g * seg_len;
          const float* cg = c + g * pairs;
          const float* sg = s + g * pairs;
          for (int k = 0; k < pairs; ++k) {
            const float a = v[k], b = v[k + pairs];
            v[k] = a * cg[k] - b * sg[k];
            v[k + pairs] = b * cg[k] + a * sg[k];
          }
        }
      }
    }
  });
}

}  // namespace ffvo
