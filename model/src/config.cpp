// Model config <-> flat JSON (docs/reference.md 1).
#include "ffvo/model/config.h"

#include <cmath>
#include <functional>
#include <limits>
#include <map>

#include "ffvo/runtime/error.h"

namespace ffvo::model {
namespace {

struct KeyBinding {
  std::function<void(ModelConfig&, const Json&)> set;
  std::function<Json(const ModelConfig&)> get;
  bool pose = false;
};

// The struct holds int and float: a JSON value outside their range used to be narrowed
// silently (4294967424 read as 128, 1e300 as an infinite epsilon) - a different network than the
// file says, with no error (found by fuzz/fuzz_manifest).
int int_value(const Json& v) {
  const int64_t x = v.as_int();
  if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max())
    throw Error(std::to_string(x) + " is out of range");
  return int(x);
}
float float_value(const Json& v) {
  const double x = v.as_number();
  if (!std::isfinite(x) || std::fabs(x) > double(std::numeric_limits<float>::max()))
    throw Error(v.dump() + " is out of the float range");
  return float(x);
}

template <class T>
KeyBinding int_key(T ModelConfig::*part, int T::*field, bool pose) {
  return {[=](ModelConfig& c, const Json& v) { (c.*part).*field = int_value(v); },
          [=](const ModelConfig& c) { return Json((c.*part).*field); }, pose};
}
template <class T>
KeyBinding float_key(T ModelConfig::*part, float T::*field, bool pose) {
  return {[=](ModelConfig& c, const Json& v) { (c.*part).*field = float_value(v); },
          [=](const ModelConfig& c) { return Json(double((c.*part).*field)); }, pose};
}

const std::vector<std::pair<std::string, KeyBinding>>& bindings() {
  using P = Pi3Config;
  using D = PoseDecoderConfig;
  auto pi = &ModelConfig::pi3;
  auto pd = &ModelConfig::pd;
  static const std::vector<std::pair<std::string, KeyBinding>> b = {
      {"patch_size", int_key(pi, &P::patch_size, false)},
      {"pos_grid", int_key(pi, &P::pos_grid, false)},
      {"enc_dim", int_key(pi, &P::enc_dim, false)},
      {"enc_depth", int_key(pi, &P::enc_depth, false)},
      {"enc_heads", int_key(pi, &P::enc_heads, false)},
      {"enc_mlp_dim", int_key(pi, &P::enc_mlp_dim, false)},
      {"enc_registers", int_key(pi, &P::enc_registers, false)},
      {"dec_dim", int_key(pi, &P::dec_dim, false)},
      {"dec_depth", int_key(pi, &P::dec_depth, false)},
      {"dec_heads", int_key(pi, &P::dec_heads, false)},
      {"dec_mlp_dim", int_key(pi, &P::dec_mlp_dim, false)},
      {"dec_registers", int_key(pi, &P::dec_registers, false)},
      {"head_dim", int_key(pi, &P::head_dim, false)},
      {"head_depth", int_key(pi, &P::head_depth, false)},
      {"head_heads", int_key(pi, &P::head_heads, false)},
      {"head_mlp_dim", int_key(pi, &P::head_mlp_dim, false)},
      {"cam_dim", int_key(pi, &P::cam_dim, false)},
      {"ln_eps", float_key(pi, &P::ln_eps, false)},
      {"qk_norm_eps", float_key(pi, &P::qk_norm_eps, false)},
      {"rope_base", float_key(pi, &P::rope_base, false)},
      {"pd_in_dim", int_key(pd, &D::in_dim, true)},
      {"pd_dim", int_key(pd, &D::dim, true)},
      {"pd_heads", int_key(pd, &D::heads, true)},
      {"pd_mlp_dim", int_key(pd, &D::mlp_dim, true)},
      {"pd_window", int_key(pd, &D::window, true)},
      {"pd_cam_grid_h", int_key(pd, &D::cam_grid_h, true)},
      {"pd_cam_grid_w", int_key(pd, &D::cam_grid_w, true)},
      {"pd_local_stages", int_key(pd, &D::local_stages, true)},
      {"pd_global_stages", int_key(pd, &D::global_stages, true)},
      {"pd_frame_blocks", int_key(pd, &D::frame_blocks, true)},
      {"pd_head_width", int_key(pd, &D::head_width, true)},
      {"pd_rope_base", float_key(pd, &D::rope_base, true)},
      {"pd_ln_eps", float_key(pd, &D::ln_eps, true)},
      {"pd_qk_norm_eps", float_key(pd, &D::qk_norm_eps, true)},
  };
  return b;
}

void require(bool ok, const std::string& source, const std::string& what) {
  if (!ok) throw Error(source + ": model config: " + what);
}

void check_heads(const std::string& source, const char* name, int dim, int heads, bool rope2d) {
  require(dim > 0 && heads > 0 && dim % heads == 0, source,
          std::string(name) + " width " + std::to_string(dim) + " is not divisible by its " +
              std::to_string(heads) + " heads");
  int hd = dim / heads;
  // The flash kernel takes head dims that are multiples of 16 up to 128; RoPE2D needs hd % 4.
  require(hd % 16 == 0 && hd <= 128, source,
          std::string(name) + " head dim " + std::to_string(hd) +
              " is not a multiple of 16 in [16, 128]");
  (void)rope2d;
}

}  // namespace

Pi3Config full_pi3_config() { return Pi3Config{}; }
PoseDecoderConfig full_pose_decoder_config() { return PoseDecoderConfig{}; }

void validate_config(const ModelConfig& c, const std::string& source) {
  const Pi3Config& p = c.pi3;
  for (auto v : {p.patch_size, p.pos_grid, p.enc_dim, p.enc_depth, p.enc_mlp_dim, p.dec_depth,
                 p.dec_mlp_dim, p.dec_registers, p.head_dim, p.head_depth, p.head_mlp_dim,
                 p.cam_dim})
    require(v > 0, source, "every size must be positive");
  require(p.enc_registers >= 0, source, "enc_registers must be >= 0");
  require(p.dec_dim == p.enc_dim, source, "dec_dim must equal enc_dim");
  require(p.dec_depth >= 2 && p.dec_depth % 2 == 0, source,
          "dec_depth must be even and >= 2 (frame/global pairs)");
  check_heads(source, "encoder", p.enc_dim, p.enc_heads, false);
  check_heads(source, "decoder", p.dec_dim, p.dec_heads, true);
  check_heads(source, "head decoder", p.head_dim, p.head_heads, true);
  require(p.ln_eps > 0 && p.qk_norm_eps > 0 && p.rope_base > 1, source,
          "eps must be > 0 and rope_base > 1");
  if (!c.has_pose_decoder) return;
  const PoseDecoderConfig& d = c.pd;
  require(d.in_dim == 2 * p.dec_dim, source, "pd_in_dim must be 2 * dec_dim");
  for (auto v : {d.dim, d.mlp_dim, d.cam_grid_h, d.cam_grid_w, d.head_width})
    require(v > 0, source, "every pose-decoder size must be positive");
  require(d.window >= 0 && d.local_stages >= 0 && d.global_stages >= 0 && d.frame_blocks >= 0,
          source, "pose-decoder counts must be >= 0");
  check_heads(source, "pose decoder", d.dim, d.heads, true);
  require(d.ln_eps > 0 && d.qk_norm_eps > 0 && d.rope_base > 1, source,
          "pd eps must be > 0 and pd_rope_base > 1");
}

ModelConfig parse_model_config(const Json& flat, const std::string& source) {
  if (!flat.is_object()) throw Error(source + ": model config is not a JSON object");
  ModelConfig cfg;
  static std::map<std::string, const KeyBinding*> by_name;
  if (by_name.empty())
    for (const auto& kv : bindings()) by_name[kv.first] = &kv.second;
  for (const auto& kv : flat.as_object()) {
    if (kv.first == "format_version") {
      require(kv.second.is_number() && kv.second.as_int() == 1, source,
              "format_version must be 1");
      continue;
    }
    auto it = by_name.find(kv.first);
    if (it == by_name.end()) throw Error(source + ": model config: unknown key '" + kv.first + "'");
    try {
      it->second->set(cfg, kv.second);
    } catch (const Error& e) {
      throw Error(source + ": model config key '" + kv.first + "': " + e.what());
    }
    if (it->second->pose) cfg.has_pose_decoder = true;
  }
  validate_config(cfg, source);
  return cfg;
}

Json model_config_json(const ModelConfig& cfg) {
  Json j = Json::object();
  j["format_version"] = 1;
  for (const auto& kv : bindings()) {
    if (kv.second.pose && !cfg.has_pose_decoder) continue;
    j[kv.first] = kv.second.get(cfg);
  }
  return j;
}

}  // namespace ffvo::model
