// Operation counters (ffvo/runtime/op_counters.h): atomic per-part sums, a process-wide current
// part, and the scopes' exclusive wall time (each transition charges the time since the last
// one to the part that was current).
#include "ffvo/runtime/op_counters.h"

#include <chrono>
#include <mutex>

namespace ffvo {

namespace op_counters_detail {
std::atomic<bool> g_enabled{false};
}  // namespace op_counters_detail

namespace {

struct PartSums {
  std::atomic<uint64_t> gemm_flops{0}, gemm_bytes{0}, gemm_calls{0};
  std::atomic<uint64_t> attn_flops{0}, attn_bytes{0}, attn_calls{0};
  std::atomic<uint64_t> gemm_by_peak[kPeakKindCount] = {};
  std::atomic<uint64_t> attn_by_peak[kPeakKindCount] = {};
};

int peak_index(PeakKind k) { return int(k) >= 0 && int(k) < kPeakKindCount ? int(k) : 0; }

PartSums g_sums[kOpPartCount];
std::atomic<int> g_current{int(OpPart::Other)};

// Scope bookkeeping, guarded by g_mu (scopes are coarse: tens to hundreds per forward).
std::mutex g_mu;
int g_depth = 0;  // open scopes
std::chrono::steady_clock::time_point g_segment_start;
double g_seconds[kOpPartCount] = {};

// Charges the time since the last transition to the current part; under g_mu.
void charge_segment(std::chrono::steady_clock::time_point now) {
  if (g_depth > 0) {
    const int cur = g_current.load(std::memory_order_relaxed);
    g_seconds[cur] += std::chrono::duration<double>(now - g_segment_start).count();
  }
  g_segment_start = now;
}

PartSums& current_sums() {
  const int p = g_current.load(std::memory_order_relaxed);
  return g_sums[p >= 0 && p < kOpPartCount ? p : 0];
}

}  // namespace

const char* op_part_name(OpPart p) {
  switch (p) {
    case OpPart::Other: return "other";
    case OpPart::Encoder: return "encoder";
    case OpPart::DecoderFrame: return "decoder_frame";
    case OpPart::DecoderGlobal: return "decoder_global";
    case OpPart::Heads: return "heads";
    case OpPart::PoseDecoder: return "pose_decoder";
  }
  return "unknown";
}

void set_op_counting(bool on) { op_counters_detail::g_enabled.store(on, std::memory_order_relaxed); }

void reset_op_counters() {
  std::lock_guard<std::mutex> lk(g_mu);
  for (PartSums& s : g_sums) {
    for (std::atomic<uint64_t>* a : {&s.gemm_flops, &s.gemm_bytes, &s.gemm_calls, &s.attn_flops,
                                     &s.attn_bytes, &s.attn_calls})
      a->store(0, std::memory_order_relaxed);
    for (int k = 0; k < kPeakKindCount; ++k) {
      s.gemm_by_peak[k].store(0, std::memory_order_relaxed);
      s.attn_by_peak[k].store(0, std::memory_order_relaxed);
    }
  }
  for (double& t : g_seconds) t = 0;
  g_segment_start = std::chrono::steady_clock::now();
}

OpPartCounts op_counters(OpPart p) {
  const int i = int(p) >= 0 && int(p) < kOpPartCount ? int(p) : 0;
  const PartSums& s = g_sums[i];
  OpPartCounts c;
  c.gemm_flops = s.gemm_flops.load(std::memory_order_relaxed);
  c.gemm_bytes = s.gemm_bytes.load(std::memory_order_relaxed);
  c.gemm_calls = s.gemm_calls.load(std::memory_order_relaxed);
  c.attn_flops = s.attn_flops.load(std::memory_order_relaxed);
  c.attn_bytes = s.attn_bytes.load(std::memory_order_relaxed);
  c.attn_calls = s.attn_calls.load(std::memory_order_relaxed);
  for (int k = 0; k < kPeakKindCount; ++k) {
    c.gemm_flops_by_peak[k] = s.gemm_by_peak[k].load(std::memory_order_relaxed);
    c.attn_flops_by_peak[k] = s.attn_by_peak[k].load(std::memory_order_relaxed);
  }
  std::lock_guard<std::mutex> lk(g_mu);
  c.seconds = g_seconds[i];
  return c;
}

OpPart current_op_part() { return OpPart(g_current.load(std::memory_order_relaxed)); }

void count_gemm_op(int64_t m, int64_t n, int64_t k, uint64_t bytes, PeakKind kind) {
  PartSums& s = current_sums();
  const uint64_t flops = 2 * uint64_t(m) * uint64_t(n) * uint64_t(k);
  s.gemm_flops.fetch_add(flops, std::memory_order_relaxed);
  s.gemm_by_peak[peak_index(kind)].fetch_add(flops, std::memory_order_relaxed);
  s.gemm_bytes.fetch_add(bytes, std::memory_order_relaxed);
  s.gemm_calls.fetch_add(1, std::memory_order_relaxed);
}

void count_attention_op(double flops, uint64_t bytes, PeakKind kind) {
  PartSums& s = current_sums();
  const uint64_t f = flops > 0 ? uint64_t(flops + 0.5) : 0;
  s.attn_flops.fetch_add(f, std::memory_order_relaxed);
  s.attn_by_peak[peak_index(kind)].fetch_add(f, std::memory_order_relaxed);
  s.attn_bytes.fetch_add(bytes, std::memory_order_relaxed);
  s.attn_calls.fetch_add(1, std::memory_order_relaxed);
}

OpPartScope::OpPartScope(OpPart part) {
  if (!op_counting_enabled()) return;
  active_ = true;
  std::lock_guard<std::mutex> lk(g_mu);
  charge_segment(std::chrono::steady_clock::now());
  prev_ = OpPart(g_current.load(std::memory_order_relaxed));
  g_current.store(int(part), std::memory_order_relaxed);
  ++g_depth;
}

OpPartScope::~OpPartScope() {
  if (!active_) return;
  std::lock_guard<std::mutex> lk(g_mu);
  charge_segment(std::chrono::steady_clock::now());
  g_current.store(int(prev_), std::memory_order_relaxed);
  --g_depth;
}

}  // namespace ffvo
