// Operation counters for roofline reports (issue 15 §1: `ffvo bench --roofline`): the FLOPs and
// bytes that linear() / linear_q() (2·M·N·K; packed weight + activation + output bytes) and
// attention() (4 · query-key pairs · head_dim · heads · batch, windows counted key by key;
// q, k, v, o bytes) actually executed, tagged with the "part" of the network the caller marked
// with an OpPartScope, plus the wall time spent inside each part's scopes.
//
//   set_op_counting(true);  reset_op_counters();
//   { OpPartScope s(OpPart::Encoder); ... linear(...) ...; }
//   OpPartCounts enc = op_counters(OpPart::Encoder);
//
// Off by default; when off, a GEMM or attention call pays one relaxed atomic load and a branch,
// and an OpPartScope the same. The counts are measured, not estimated: a layer called twice
// counts twice, an M-chunked layer counts its weight bytes once per chunk (the bytes each call
// streams, not the compulsory DRAM traffic).
//
// The current part is process-wide, not per thread, so that GEMMs run by pool workers on the
// caller's behalf (the model's frame-parallel encoder and heads call linear() on worker
// threads) are attributed to the part the driving thread set. Scopes must therefore be opened
// by one driving thread at a time, properly nested; the innermost open scope is the current
// part, and its wall time is charged to it alone (an outer scope's time excludes its inner
// scopes', so nothing is counted twice). Calls made outside every scope count as Other. The
// adds are atomic (std::atomic<uint64_t>), so concurrent calls from any thread are safe.
#pragma once
#include <atomic>
#include <cstdint>

#include "ffvo/runtime/peak.h"

namespace ffvo {

enum class OpPart : int {
  Other = 0,      // outside every scope
  Encoder,        // pi3 encoder (patch embedding + ViT blocks), all frames
  DecoderFrame,   // decoder blocks with frame (per-frame) attention
  DecoderGlobal,  // decoder blocks with global (all-frame) attention
  Heads,          // point, confidence and camera decoders + their linear heads
  PoseDecoder,    // the FFVO pose decoder
};
constexpr int kOpPartCount = 6;

// Stable short name: "other", "encoder", "decoder_frame", "decoder_global", "heads",
// "pose_decoder".
const char* op_part_name(OpPart p);

struct OpPartCounts {
  uint64_t gemm_flops = 0, gemm_bytes = 0, gemm_calls = 0;
  uint64_t attn_flops = 0, attn_bytes = 0, attn_calls = 0;
  // The same FLOPs split by the instruction family of the kernel that ran them (peak.h:
  // peak_for_gemm(layer), peak_for_attention(precision)), indexed by int(PeakKind): an int8
  // blob's f32 / bf16 head layers run FMA kernels, its backbone the int8 ones.
  uint64_t gemm_flops_by_peak[kPeakKindCount] = {};
  uint64_t attn_flops_by_peak[kPeakKindCount] = {};
  double seconds = 0;  // wall time inside this part's scopes (innermost scope wins)
};

namespace op_counters_detail {
extern std::atomic<bool> g_enabled;
}  // namespace op_counters_detail

// Turns counting on or off (process-wide). Off by default.
void set_op_counting(bool on);
inline bool op_counting_enabled() {
  return op_counters_detail::g_enabled.load(std::memory_order_relaxed);
}
// Zeroes every part's counters and times (does not change the enabled state or open scopes).
void reset_op_counters();
OpPartCounts op_counters(OpPart p);
// The part calls are attributed to now (Other outside every scope).
OpPart current_op_part();

// Adds one call to the current part; callers check op_counting_enabled() first (the runtime's
// linear(), linear_q() and attention() do).
void count_gemm_op(int64_t m, int64_t n, int64_t k, uint64_t bytes, PeakKind kind);
void count_attention_op(double flops, uint64_t bytes, PeakKind kind);

// Marks a region of the network as `part` for its lifetime. Does nothing when counting is off
// at construction. Not copyable; open and close on the same (driving) thread, nested LIFO.
class OpPartScope {
 public:
  explicit OpPartScope(OpPart part);
  ~OpPartScope();
  OpPartScope(const OpPartScope&) = delete;
  OpPartScope& operator=(const OpPartScope&) = delete;

 private:
  bool active_ = false;
  OpPart prev_ = OpPart::Other;
};

}  // namespace ffvo
