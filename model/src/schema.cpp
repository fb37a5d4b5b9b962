// Tensor lists of pi3 (spec/pi3.md 8.1) and the FFVO pose decoder (docs/reference.md 2).
#include "ffvo/model/schema.h"

namespace ffvo::model {
namespace {

using Shape = std::vector<int64_t>;

struct Builder {
  std::vector<ExpectedTensor> out;
  void vec(const std::string& name, Shape s, bool optional = false) {
    out.push_back({name, std::move(s), TensorRole::Vector, optional});
  }
  void linear(const std::string& name, int64_t n, int64_t k, bool bias = true,
              bool optional = false) {
    out.push_back({name + ".weight", {n, k}, TensorRole::Linear, optional});
    if (bias) vec(name + ".bias", {n}, optional);
  }
  void norm(const std::string& name, int64_t d) {
    vec(name + ".weight", {d});
    vec(name + ".bias", {d});
  }
  // One transformer block: pre-norm attention + MLP, optional LayerScale and QK-norm.
  void block(const std::string& p, int64_t d, int64_t heads, int64_t mlp, bool layer_scale,
             bool qk_norm) {
    norm(p + "norm1", d);
    linear(p + "attn.qkv", 3 * d, d);
    if (qk_norm) {
      norm(p + "attn.q_norm", d / heads);
      norm(p + "attn.k_norm", d / heads);
    }
    linear(p + "attn.proj", d, d);
    if (layer_scale) vec(p + "ls1.gamma", {d});
    norm(p + "norm2", d);
    linear(p + "mlp.fc1", mlp, d);
    linear(p + "mlp.fc2", d, mlp);
    if (layer_scale) vec(p + "ls2.gamma", {d});
  }
  void head_decoder(const std::string& p, const Pi3Config& c, int64_t c_out) {
    linear(p + "projects", c.head_dim, 2 * c.dec_dim);
    for (int j = 0; j < c.head_depth; ++j)
      block(p + "blocks." + std::to_string(j) + ".", c.head_dim, c.head_heads, c.head_mlp_dim,
            false, false);
    linear(p + "linear_out", c_out, c.head_dim);
  }
  // pi3's camera_head form; rot_out = 9 (pi3) or 6 (FFVO).
  void camera_head(const std::string& p, int64_t width, int64_t rot_out) {
    for (int b = 0; b < 2; ++b)
      for (int l = 1; l <= 3; ++l)
        linear(p + "res_conv." + std::to_string(b) + ".res_conv" + std::to_string(l), width,
               width);
    linear(p + "more_mlps.0", width, width);
    linear(p + "more_mlps.2", width, width);
    linear(p + "fc_t", 3, width);
    linear(p + "fc_rot", rot_out, width);
  }
};

bool starts_with(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }

}  // namespace

std::vector<ExpectedTensor> pi3_schema(const Pi3Config& c, bool with_camera) {
  Builder b;
  const int64_t d = c.enc_dim, p = c.patch_size;
  b.vec("image_mean", {1, 3, 1, 1});
  b.vec("image_std", {1, 3, 1, 1});
  b.out.push_back({"encoder.patch_embed.proj.weight", {d, 3, p, p}, TensorRole::Linear, false});
  b.vec("encoder.patch_embed.proj.bias", {d});
  b.vec("encoder.cls_token", {1, 1, d});
  b.vec("encoder.pos_embed", {1, 1 + int64_t(c.pos_grid) * c.pos_grid, d});
  if (c.enc_registers > 0) b.vec("encoder.register_tokens", {1, c.enc_registers, d});
  for (int i = 0; i < c.enc_depth; ++i)
    b.block("encoder.blocks." + std::to_string(i) + ".", d, c.enc_heads, c.enc_mlp_dim, true,
            false);
  b.norm("encoder.norm", d);
  b.vec("register_token", {1, 1, c.dec_registers, c.dec_dim});
  for (int i = 0; i < c.dec_depth; ++i)
    b.block("decoder." + std::to_string(i) + ".", c.dec_dim, c.dec_heads, c.dec_mlp_dim, true,
            true);
  b.head_decoder("point_decoder.", c, c.head_dim);
  b.linear("point_head.proj", 3 * p * p, c.head_dim);
  b.head_decoder("conf_decoder.", c, c.head_dim);
  b.linear("conf_head.proj", p * p, c.head_dim);
  if (with_camera) {
    b.head_decoder("camera_decoder.", c, c.cam_dim);
    b.camera_head("camera_head.", c.cam_dim, 9);
  }
  return b.out;
}

std::vector<ExpectedTensor> pose_decoder_schema(const PoseDecoderConfig& c) {
  Builder b;
  const std::string p = "pose_decoder.";
  const int64_t d = c.dim;
  b.linear(p + "projects", d, c.in_dim);
  b.vec(p + "cam_embed", {c.cam_tokens(), d});
  for (int s = 0; s < c.stages(); ++s) {
    std::string sp = p + "stages." + std::to_string(s) + ".";
    b.block(sp + "frame.", d, c.heads, c.mlp_dim, true, true);
    std::string t = sp + "temporal.";
    b.norm(t + "norm_q", d);
    b.norm(t + "norm_kv", d);
    b.linear(t + "attn.q", d, d);
    b.linear(t + "attn.kv", 2 * d, d);
    b.norm(t + "attn.q_norm", d / c.heads);
    b.norm(t + "attn.k_norm", d / c.heads);
    b.linear(t + "attn.proj", d, d);
    b.vec(t + "ls1.gamma", {d});
    b.norm(t + "norm2", d);
    b.linear(t + "mlp.fc1", c.mlp_dim, d);
    b.linear(t + "mlp.fc2", d, c.mlp_dim);
    b.vec(t + "ls2.gamma", {d});
  }
  for (int j = 0; j < c.frame_blocks; ++j)
    b.block(p + "frame_blocks." + std::to_string(j) + ".", d, c.heads, c.mlp_dim, true, true);
  b.linear(p + "linear_out", c.head_width, d);
  b.camera_head(p + "head.", c.head_width, 6);
  b.linear(p + "aux_head", int64_t(2 * c.window + 1) * 9, d, true, /*optional=*/true);
  return b.out;
}

std::vector<ExpectedTensor> model_schema(const ModelConfig& c, bool with_camera) {
  auto s = pi3_schema(c.pi3, with_camera);
  if (c.has_pose_decoder) {
    auto pd = pose_decoder_schema(c.pd);
    s.insert(s.end(), pd.begin(), pd.end());
  }
  return s;
}

bool is_pi3_camera_tensor(const std::string& n) {
  return starts_with(n, "camera_decoder.") || starts_with(n, "camera_head.");
}
bool is_pose_aux_tensor(const std::string& n) { return starts_with(n, "pose_decoder.aux_head."); }

std::string shape_string(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

}  // namespace ffvo::model
