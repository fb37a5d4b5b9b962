// safetensors -> .ffvo (model/include/ffvo/model/convert.h).
#include "ffvo/model/convert.h"
#include "ffvo/model/run_defaults.h"

#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "ffvo/model/schema.h"
#include "ffvo/quant/blob_writer.h"
#include "ffvo/quant/formats.h"
#include "ffvo/quant/int8.h"
#include "ffvo/quant/safetensors.h"
#include "ffvo/runtime/blob.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/gemm.h"

namespace ffvo::model {
namespace {

using quant::SafetensorsFile;
using quant::SafetensorsTensor;

bool starts_with(const std::string& s, const std::string& p) { return s.rfind(p, 0) == 0; }

quant::BlobTensorSpec spec(const std::string& name, DType dt, std::vector<int64_t> shape,
                           const std::string& layout = kLayoutRowMajor,
                           const std::string& scale = "") {
  quant::BlobTensorSpec s;
  s.name = name;
  s.dtype = dt;
  s.shape = std::move(shape);
  s.layout = layout;
  s.scale_tensor = scale;
  return s;
}

// Flat config JSON of a checkpoint's metadata, or null.
Json metadata_config(const SafetensorsFile& f) {
  for (const auto& kv : f.metadata())
    if (kv.first == "ffvo_config") return Json::parse(kv.second, f.path() + ": ffvo_config");
  return Json();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw file_error(path, "cannot open config file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// GEMM layers that are heads after the decoders: f32 in every mode.
bool is_float_head(const std::string& layer) {
  return layer == "point_head.proj" || layer == "conf_head.proj" ||
         starts_with(layer, "camera_head.") || starts_with(layer, "pose_decoder.head.") ||
         starts_with(layer, "pose_decoder.aux_head");
}

WeightType weight_type_of(const std::string& fmt) {
  if (fmt == "s8") return WeightType::S8;
  if (fmt == "bf16") return WeightType::BF16;
  if (fmt == "f16") return WeightType::F16;
  return WeightType::F32;
}

DType dtype_of(WeightType t) {
  switch (t) {
    case WeightType::S8: return DType::S8;
    case WeightType::BF16: return DType::BF16;
    case WeightType::F16: return DType::F16;
    default: return DType::F32;
  }
}

}  // namespace

bool parse_precision(const std::string& s, Precision* out) {
  if (s == "f32" || s == "fp32") *out = Precision::F32;
  else if (s == "bf16") *out = Precision::BF16;
  else if (s == "f16" || s == "fp16") *out = Precision::F16;
  else if (s == "int8" || s == "s8") *out = Precision::Int8;
  else return false;
  return true;
}

const char* precision_name(Precision p) {
  switch (p) {
    case Precision::F32: return "f32";
    case Precision::BF16: return "bf16";
    case Precision::F16: return "f16";
    case Precision::Int8: return "int8";
  }
  return "?";
}

std::vector<std::string> default_int8_keep_16bit() {
  return {"encoder.patch_embed.proj", "point_decoder.linear_out", "conf_decoder.linear_out",
          "camera_decoder.linear_out", "pose_decoder.linear_out"};
}

std::string layer_format(const std::string& layer, Precision p, const ConvertOptions& opts) {
  if (p == Precision::F32 || is_float_head(layer)) return "f32";
  if (p == Precision::BF16) return "bf16";
  if (p == Precision::F16) return "f16";
  const auto keep = opts.keep_16bit_given ? opts.keep_16bit : default_int8_keep_16bit();
  for (const auto& k : keep)
    if (!k.empty() && starts_with(layer, k)) return "bf16";
  return "s8";
}

ConvertResult convert_checkpoint(const std::string& in_path, const std::string& pose_path,
                                 const std::string& out_path, const ConvertOptions& opts) {
  std::vector<std::unique_ptr<SafetensorsFile>> files;
  files.push_back(std::make_unique<SafetensorsFile>(in_path));
  if (!pose_path.empty()) files.push_back(std::make_unique<SafetensorsFile>(pose_path));

  // Config: --config, else the merged metadata, else the full model.
  Json flat = Json::object();
  std::string cfg_source = in_path;
  if (!opts.config_path.empty()) {
    flat = Json::parse(read_text(opts.config_path), opts.config_path);
    cfg_source = opts.config_path;
  } else {
    for (const auto& f : files) {
      Json m = metadata_config(*f);
      if (m.is_null()) continue;
      if (!m.is_object()) throw file_error(f->path(), "ffvo_config metadata is not an object");
      for (const auto& kv : m.as_object()) flat[kv.first] = kv.second;
    }
  }
  ConvertResult res;
  res.config = parse_model_config(flat, cfg_source);
  const ModelConfig& cfg = res.config;

  // Every tensor of every input, by name (a name in two files is refused).
  std::unordered_map<std::string, std::pair<const SafetensorsFile*, const SafetensorsTensor*>> by;
  bool has_camera = false;
  for (const auto& f : files)
    for (const auto& t : f->tensors()) {
      if (by.count(t.name))
        throw file_error(f->path(), "tensor '" + t.name + "' is also in " + by[t.name].first->path());
      by[t.name] = {f.get(), &t};
      if (is_pi3_camera_tensor(t.name)) has_camera = true;
    }
  auto schema = model_schema(cfg, has_camera);
  std::unordered_set<std::string> known;
  for (const auto& e : schema) known.insert(e.name);
  for (const auto& kv : by)
    if (!known.count(kv.first))
      throw file_error(kv.second.first->path(),
                       "tensor '" + kv.first + "' " + kv.second.second->shape_string() +
                           " is not part of the model config (unexpected tensor)");
  for (const auto& e : schema) {
    auto it = by.find(e.name);
    if (it == by.end()) {
      if (e.optional) continue;
      throw file_error(in_path + (pose_path.empty() ? "" : " + " + pose_path),
                       "tensor '" + e.name + "' is missing (expected " + shape_string(e.shape) + ")");
    }
    const SafetensorsTensor& t = *it->second.second;
    if (t.shape != e.shape)
      throw file_error(it->second.first->path(), "tensor '" + e.name + "' has shape " +
                                                     t.shape_string() + ", expected " +
                                                     shape_string(e.shape));
    if (!t.supported)
      throw file_error(it->second.first->path(),
                       "tensor '" + e.name + "' has unsupported dtype " + t.dtype_name);
  }

  quant::BlobWriter w;
  w.set_meta(kBlobKeyConfig, model_config_json(cfg).dump());
  w.set_meta("precision", precision_name(opts.precision));
  w.set_meta(kBlobKeyConverterVersion, "ffvo-convert 1");
  w.set_meta(kBlobKeySourceHash, in_path + (pose_path.empty() ? "" : "+" + pose_path));
  check_run_defaults(opts.run_defaults, out_path, cfg.pi3.patch_size);
  add_run_defaults(w, opts.run_defaults);
  res.recipe = Json::object();
  for (const auto& e : schema) {
    auto it = by.find(e.name);
    if (it == by.end()) continue;
    if (opts.drop_pi3_camera && is_pi3_camera_tensor(e.name)) continue;
    const SafetensorsFile& f = *it->second.first;
    const SafetensorsTensor& t = *it->second.second;
    std::vector<float> v(size_t(t.numel()));
    f.read_f32(t, v.data());
    if (e.role == TensorRole::Vector) {
      std::vector<uint8_t> bytes(v.size() * 4);
      std::memcpy(bytes.data(), v.data(), bytes.size());
      w.add_owned(spec(e.name, DType::F32, e.shape), std::move(bytes));
      continue;
    }
    const std::string layer = e.name.substr(0, e.name.size() - 7);  // strip ".weight"
    const int64_t n = e.shape[0], k = int64_t(v.size()) / n;
    const std::string fmt = layer_format(layer, opts.precision, opts);
    const WeightType wt = weight_type_of(fmt);
    res.recipe[layer] = fmt;
    // The bias is needed inside packed panels; read it now (it is also stored on its own).
    std::vector<float> bias;
    if (auto bt = by.find(layer + ".bias"); bt != by.end()) {
      bias.resize(size_t(bt->second.second->numel()));
      bt->second.first->read_f32(*bt->second.second, bias.data());
    }
    std::vector<int8_t> q;
    std::vector<float> scale;
    std::vector<uint16_t> half;
    const void* src = v.data();
    if (wt == WeightType::S8) {
      q.resize(v.size());
      scale.resize(size_t(n));
      quant::quantize_per_channel_s8(e.name, v.data(), n, k, q.data(), scale.data());
      src = q.data();
    } else if (wt == WeightType::BF16 || wt == WeightType::F16) {
      half.resize(v.size());
      if (wt == WeightType::BF16) quant::f32_to_bf16(v.data(), half.data(), v.size());
      else quant::f32_to_f16(v.data(), half.data(), v.size());
      src = half.data();
    }
    if (opts.packed) {
      PackedLinear pk = pack_linear(wt, src, n, k, scale.empty() ? nullptr : scale.data(),
                                    bias.empty() ? nullptr : bias.data(), nullptr);
      std::vector<uint8_t> bytes(pk.data(), pk.data() + pk.bytes());
      w.add_owned(spec(e.name, dtype_of(wt), {n, k}, packed_layout_tag(wt)), std::move(bytes));
      continue;
    }
    const size_t esz = dtype_size(dtype_of(wt));
    std::vector<uint8_t> bytes(v.size() * esz);
    std::memcpy(bytes.data(), src, bytes.size());
    if (wt == WeightType::S8) {
      const std::string sname = e.name + "_scale";
      w.add_owned(spec(e.name, DType::S8, {n, k}, kLayoutRowMajor, sname), std::move(bytes));
      std::vector<uint8_t> sb(scale.size() * 4);
      std::memcpy(sb.data(), scale.data(), sb.size());
      w.add_owned(spec(sname, DType::F32, {n}), std::move(sb));
    } else {
      w.add_owned(spec(e.name, dtype_of(wt), {n, k}), std::move(bytes));
    }
  }
  w.set_meta(kBlobKeyQuantRecipe, res.recipe.dump());
  res.n_tensors = w.n_tensors();
  res.bytes = w.write(out_path);
  return res;
}

}  // namespace ffvo::model
