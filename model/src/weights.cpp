// Blob -> bound weights, after checking the blob against the config's schema.
#include "ffvo/model/weights.h"

#include <unordered_map>
#include <unordered_set>

#include "ffvo/model/schema.h"
#include "ffvo/runtime/error.h"

namespace ffvo::model {
namespace {

Error tensor_error(const Blob& blob, const std::string& name, const std::string& problem) {
  return file_error(blob.path(), "tensor '" + name + "': " + problem);
}

std::vector<int64_t> dims_of(const BlobTensor& t) {
  return std::vector<int64_t>(t.dims, t.dims + t.ndim);
}

bool weight_type_of(DType d, WeightType* out) {
  switch (d) {
    case DType::F32: *out = WeightType::F32; return true;
    case DType::F16: *out = WeightType::F16; return true;
    case DType::BF16: *out = WeightType::BF16; return true;
    case DType::S8: *out = WeightType::S8; return true;
    default: return false;
  }
}

// [N][K] of a GEMM weight as stored: the expected dims, or [N][prod(rest)] for the patch embed.
bool linear_shape_ok(const BlobTensor& t, const std::vector<int64_t>& expect) {
  if (dims_of(t) == expect) return true;
  if (t.ndim != 2 || expect.empty() || t.dims[0] != expect[0]) return false;
  int64_t k = 1;
  for (size_t i = 1; i < expect.size(); ++i) k *= expect[i];
  return t.dims[1] == k;
}

void check_entry(const Blob& blob, const BlobTensor& t, const ExpectedTensor& e) {
  if (e.role == TensorRole::Vector) {
    if (dims_of(t) != e.shape)
      throw tensor_error(blob, e.name, "shape " + t.shape_string() + ", expected " +
                                           shape_string(e.shape));
    if (t.dtype != DType::F32 || !t.row_major())
      throw tensor_error(blob, e.name, std::string("unsupported dtype ") + dtype_name(t.dtype) +
                                           " / layout " + t.layout + " (expected F32 ROWMAJOR)");
    return;
  }
  if (!linear_shape_ok(t, e.shape))
    throw tensor_error(blob, e.name,
                       "shape " + t.shape_string() + ", expected " + shape_string(e.shape));
  WeightType wt;
  if (!weight_type_of(t.dtype, &wt))
    throw tensor_error(blob, e.name, std::string("unsupported dtype ") + dtype_name(t.dtype));
  if (t.row_major() && wt == WeightType::S8) {
    const BlobTensor* s = blob.scale_of(t);
    if (!s || s->dtype != DType::F32 || s->numel() != t.dims[0])
      throw tensor_error(blob, e.name, "int8 weight without an f32 per-channel scale of " +
                                           std::to_string(t.dims[0]) + " values");
  }
}

// Which S8 layers may be narrowed (runtime gemm.h: narrow_s8_weights) where the CPU prefers
// it: the backbone (encoder, decoder) and the dense point / confidence heads, which hold
// nearly all of the network's int8 FLOPs. The pose-producing heads (π³'s camera decoder, the
// FFVO pose decoder) keep full-range weights and take the exact int16-widening kernel: on the
// shipped model, narrowing them too multiplied the int8 pose error against f32 by 2.4
// (FFVO rotation 0.076 -> 0.186 deg, π³-head translation 3x), while narrowing only the rest
// left it unchanged (0.065 deg; docs/perf_gemm.md "Narrow int8 weights").
// FFVO_INT8_NARROW=all narrows these too (a diagnostic: it reproduces that measurement).
bool narrowing_allowed(const std::string& layer) {
  return s8_narrow_mode() == S8NarrowMode::All ||
         (layer.rfind("pose_decoder.", 0) != 0 && layer.rfind("camera_decoder.", 0) != 0);
}

class Binder {
 public:
  Binder(const Blob& blob, ThreadPool* pool, WeightSummary* sum)
      : blob_(blob), pool_(pool), sum_(sum) {}

  const float* vec(const std::string& name) const {
    const BlobTensor* t = blob_.find(name);
    if (!t) throw tensor_error(blob_, name, "missing");
    return static_cast<const float*>(t->data);
  }
  Norm norm(const std::string& p) const { return {vec(p + ".weight"), vec(p + ".bias")}; }

  Linear linear(const std::string& p) const {
    Linear l;
    l.name = p;
    const BlobTensor& w = blob_.get(p + ".weight");
    const BlobTensor* b = blob_.find(p + ".bias");
    const float* bias = b ? static_cast<const float*>(b->data) : nullptr;
    WeightType wt;
    if (!weight_type_of(w.dtype, &wt))
      throw tensor_error(blob_, w.name, std::string("unsupported dtype ") + dtype_name(w.dtype));
    int64_t n = w.dims[0], k = w.numel() / n;
    if (w.row_major()) {
      const float* scale = nullptr;
      if (wt == WeightType::S8) scale = static_cast<const float*>(blob_.scale_of(w)->data);
      l.w = pack_linear(wt, w.data, n, k, scale, bias, pool_);
      blob_.release(w);  // the packed copy replaces the mapped pages
      ++sum_->packed_at_load;
    } else {
      l.w = view_packed_linear(wt, n, k, w.data, w.size, w.layout,
                               blob_.path() + ": tensor " + w.name);
      ++sum_->packed_views;
    }
    // Where the fast int8 instruction saturates on full-range weights (x86 without AVX-512),
    // a narrowed copy runs the vpmaddubsw kernel exactly (runtime gemm.h: narrow_s8_weights).
    if (wt == WeightType::S8 && !l.w.s8_narrow() && s8_narrow_preferred() &&
        narrowing_allowed(p)) {
      l.w = narrow_s8_weights(l.w, pool_);
      blob_.release(w);  // the view's mapped pages are no longer read
      ++sum_->narrowed_s8;
    }
    sum_->linear_bytes[int(wt)] += l.w.bytes();
    ++sum_->n_linear[int(wt)];
    return l;
  }

  BlockWeights block(const std::string& p, bool layer_scale, bool qk_norm) const {
    BlockWeights b;
    b.name = p;
    b.norm1 = norm(p + "norm1");
    b.qkv = linear(p + "attn.qkv");
    if (qk_norm) {
      b.q_norm = norm(p + "attn.q_norm");
      b.k_norm = norm(p + "attn.k_norm");
    }
    b.proj = linear(p + "attn.proj");
    b.norm2 = norm(p + "norm2");
    b.fc1 = linear(p + "mlp.fc1");
    b.fc2 = linear(p + "mlp.fc2");
    if (layer_scale) {
      b.ls1 = vec(p + "ls1.gamma");
      b.ls2 = vec(p + "ls2.gamma");
    }
    return b;
  }

  HeadDecoderWeights head_decoder(const std::string& p, int depth) const {
    HeadDecoderWeights h;
    h.projects = linear(p + "projects");
    for (int j = 0; j < depth; ++j)
      h.blocks.push_back(block(p + "blocks." + std::to_string(j) + ".", false, false));
    h.linear_out = linear(p + "linear_out");
    return h;
  }

  CameraHeadWeights camera_head(const std::string& p) const {
    CameraHeadWeights c;
    for (int b = 0; b < 2; ++b)
      for (int l = 0; l < 3; ++l)
        c.res[b][l] = linear(p + "res_conv." + std::to_string(b) + ".res_conv" +
                             std::to_string(l + 1));
    c.more0 = linear(p + "more_mlps.0");
    c.more2 = linear(p + "more_mlps.2");
    c.fc_t = linear(p + "fc_t");
    c.fc_rot = linear(p + "fc_rot");
    return c;
  }

 private:
  const Blob& blob_;
  ThreadPool* pool_;
  WeightSummary* sum_;
};

}  // namespace

bool check_blob_against_schema(const Blob& blob, const ModelConfig& cfg) {
  std::unordered_set<std::string> companions;
  bool has_camera = false;
  for (const auto& t : blob.tensors()) {
    if (t.scale_index != kBlobNoTensor) companions.insert(blob.tensor(t.scale_index).name);
    if (t.zero_index != kBlobNoTensor) companions.insert(blob.tensor(t.zero_index).name);
    if (is_pi3_camera_tensor(t.name)) has_camera = true;
  }
  auto schema = model_schema(cfg, has_camera);
  std::unordered_map<std::string, const ExpectedTensor*> by_name;
  for (const auto& e : schema) by_name[e.name] = &e;
  for (const auto& t : blob.tensors()) {
    if (companions.count(t.name)) continue;
    if (!by_name.count(t.name))
      throw tensor_error(blob, t.name, "unexpected tensor (not in the model config's schema)");
  }
  for (const auto& e : schema) {
    const BlobTensor* t = blob.find(e.name);
    if (!t) {
      if (e.optional) continue;
      throw tensor_error(blob, e.name, "missing (expected shape " + shape_string(e.shape) + ")");
    }
    check_entry(blob, *t, e);
  }
  return has_camera;
}

ModelWeights::ModelWeights(const std::string& path, ThreadPool* pool)
    : blob_(std::make_unique<Blob>(path)) {
  const Blob& blob = *blob_;
  cfg_ = parse_model_config(blob.meta_json(kBlobKeyConfig), path);
  bool has_camera = check_blob_against_schema(blob, cfg_);
  Binder b(blob, pool, &summary_);
  const Pi3Config& c = cfg_.pi3;

  const float* mean = b.vec("image_mean");
  const float* stdv = b.vec("image_std");
  for (int i = 0; i < 3; ++i) {
    pi3_.image_mean[i] = mean[i];
    pi3_.image_std[i] = stdv[i];
    if (!(stdv[i] > 0)) throw tensor_error(blob, "image_std", "values must be positive");
  }
  pi3_.patch_embed = b.linear("encoder.patch_embed.proj");
  pi3_.cls_token = b.vec("encoder.cls_token");
  pi3_.pos_embed = b.vec("encoder.pos_embed");
  if (c.enc_registers > 0) pi3_.enc_registers = b.vec("encoder.register_tokens");
  for (int i = 0; i < c.enc_depth; ++i)
    pi3_.encoder.push_back(b.block("encoder.blocks." + std::to_string(i) + ".", true, false));
  pi3_.encoder_norm = b.norm("encoder.norm");
  pi3_.dec_registers = b.vec("register_token");
  for (int i = 0; i < c.dec_depth; ++i)
    pi3_.decoder.push_back(b.block("decoder." + std::to_string(i) + ".", true, true));
  pi3_.point_decoder = b.head_decoder("point_decoder.", c.head_depth);
  pi3_.point_head = b.linear("point_head.proj");
  pi3_.conf_decoder = b.head_decoder("conf_decoder.", c.head_depth);
  pi3_.conf_head = b.linear("conf_head.proj");
  pi3_.has_camera = has_camera;
  if (has_camera) {
    pi3_.camera_decoder = b.head_decoder("camera_decoder.", c.head_depth);
    pi3_.camera_head = b.camera_head("camera_head.");
  }

  if (cfg_.has_pose_decoder) {
    const PoseDecoderConfig& d = cfg_.pd;
    const std::string p = "pose_decoder.";
    pd_.projects = b.linear(p + "projects");
    pd_.cam_embed = b.vec(p + "cam_embed");
    for (int s = 0; s < d.stages(); ++s) {
      std::string sp = p + "stages." + std::to_string(s) + ".";
      pd_.stage_frame.push_back(b.block(sp + "frame.", true, true));
      std::string t = sp + "temporal.";
      TemporalWeights tw;
      tw.norm_q = b.norm(t + "norm_q");
      tw.norm_kv = b.norm(t + "norm_kv");
      tw.q = b.linear(t + "attn.q");
      tw.kv = b.linear(t + "attn.kv");
      tw.q_norm = b.norm(t + "attn.q_norm");
      tw.k_norm = b.norm(t + "attn.k_norm");
      tw.proj = b.linear(t + "attn.proj");
      tw.ls1 = b.vec(t + "ls1.gamma");
      tw.norm2 = b.norm(t + "norm2");
      tw.fc1 = b.linear(t + "mlp.fc1");
      tw.fc2 = b.linear(t + "mlp.fc2");
      tw.ls2 = b.vec(t + "ls2.gamma");
      pd_.stage_temporal.push_back(std::move(tw));
    }
    for (int j = 0; j < d.frame_blocks; ++j)
      pd_.frame_blocks.push_back(b.block(p + "frame_blocks." + std::to_string(j) + ".", true, true));
    pd_.linear_out = b.linear(p + "linear_out");
    pd_.head = b.camera_head(p + "head.");
  }
}

std::string ModelWeights::precision() const {
  const std::string* p = blob_->find_meta("precision");
  return p ? *p : std::string("f32");
}

}  // namespace ffvo::model
