// ffvo convert: safetensors checkpoint(s) -> .ffvo weight blob (docs/model.md).
#include <cstdio>
#include <sstream>

#include "args.h"
#include "command.h"
#include "ffvo/model/convert.h"
#include "ffvo/runtime/error.h"
#include "run_settings.h"

namespace ffvo::cli {

// Shared with cmd_quantize.cpp.
std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ','))
    if (!tok.empty()) v.push_back(tok);
  return v;
}

model::ConvertOptions convert_options_from(const Args& a) {
  model::ConvertOptions o;
  if (!model::parse_precision(a.str("precision"), &o.precision))
    throw Error("--precision: '" + a.str("precision") + "' is not one of f32, bf16, f16, int8");
  o.config_path = a.str("config");
  if (a.has("keep-16bit")) {
    o.keep_16bit = split_list(a.str("keep-16bit"));
    o.keep_16bit_given = true;
  }
  return o;
}

namespace {

int cmd_convert(int argc, char** argv) {
  Args a(
      "ffvo convert IN.safetensors [--pose-decoder POSE.safetensors] --out MODEL.ffvo\n"
      "             [--precision f32|bf16|f16|int8] [--config CONFIG.json] [--packed]\n"
      "             [--native-width W --default-chunk C --default-overlap O --default-conf X]\n"
      "Checks every tensor name and shape against the model config (from --config, else the\n"
      "checkpoint's ffvo_config metadata, else the full pi3), then writes the weight blob.\n"
      "The --native-width / --default-* values are the settings the model was trained for:\n"
      "`ffvo run` uses them when its own flags are not given (docs/blob_format.md).");
  a.option("pose-decoder", "", "safetensors with the pose_decoder.* tensors (and pd_* config)");
  a.option("out", "", "output .ffvo blob");
  a.option("precision", "f32", "GEMM weight storage: f32, bf16, f16 or int8");
  a.option("config", "", "flat model-config JSON file (docs/reference.md 1)");
  a.option("keep-16bit", "",
           "int8: comma-separated layer-name prefixes kept in bf16 (default: patch embed and "
           "the head decoders' linear_out)");
  a.flag("packed", "store GEMM weights pre-packed for this runtime (zero-copy load)");
  a.flag("drop-pi3-camera", "leave pi3's camera_decoder / camera_head out of the blob");
  declare_run_default_flags(a);
  int code = 0;
  if (!a.parse(argc, argv, &code)) return code;
  if (a.positional().size() != 1 || a.str("out").empty()) {
    std::fprintf(stderr, "ffvo convert: need one input checkpoint and --out\n%s\n",
                 a.help_text().c_str());
    return kExitUsage;
  }
  model::ConvertOptions o = convert_options_from(a);
  o.packed = a.has("packed");
  o.drop_pi3_camera = a.has("drop-pi3-camera");
  o.run_defaults = run_defaults_from_flags(a);
  model::ConvertResult r =
      model::convert_checkpoint(a.positional()[0], a.str("pose-decoder"), a.str("out"), o);
  size_t counts[4] = {0, 0, 0, 0};
  for (const auto& kv : r.recipe.as_object()) {
    const std::string& f = kv.second.as_string();
    counts[f == "f32" ? 0 : f == "bf16" ? 1 : f == "f16" ? 2 : 3]++;
  }
  std::printf("%s: %zu tensors, %.1f MiB, precision %s (GEMM layers: %zu f32, %zu bf16, %zu f16, "
              "%zu s8)%s%s\n",
              a.str("out").c_str(), r.n_tensors, double(r.bytes) / (1 << 20),
              model::precision_name(o.precision), counts[0], counts[1], counts[2], counts[3],
              o.packed ? ", packed" : "", r.config.has_pose_decoder ? ", with pose decoder" : "");
  std::printf("run defaults: %s\n", describe_run_defaults(o.run_defaults).c_str());
  return kExitOk;
}

}  // namespace

FFVO_COMMAND(convert, "safetensors checkpoint -> .ffvo weight blob", cmd_convert);

}  // namespace ffvo::cli
