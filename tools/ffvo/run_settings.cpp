#include "run_settings.h"

namespace ffvo::cli {

void declare_run_setting_flags(Args& a) {
  a.option("width", "", "network input width (multiple of 14); the height keeps the aspect (default: the model's, else 518)")
      .option("chunk", "", "frames per chunk (default: the model's, else 120)")
      .option("overlap", "", "frames shared by consecutive chunks, at most chunk/2 (default: the model's, else 60)")
      .option("conf", "", "map: keep pixels with sigmoid(confidence) above this (default: the model's, else 0.1)");
}

model::RunSettingsRequest run_settings_request(const Args& a) {
  model::RunSettingsRequest r;
  r.given_prefix = "--";
  if (a.has("width")) r.width = a.i("width");
  if (a.has("chunk")) r.chunk = a.i("chunk");
  if (a.has("overlap")) r.overlap = a.i("overlap");
  if (a.has("conf")) r.conf = a.f("conf");
  return r;
}

void declare_run_default_flags(Args& a) {
  a.option("native-width", "", "store the network input width the model was trained at (blob key native_input_width)")
      .option("default-chunk", "", "store the chunk length `ffvo run` should use (default_chunk)")
      .option("default-overlap", "", "store the chunk overlap (default_overlap)")
      .option("default-conf", "", "store the map confidence threshold (default_conf_threshold)");
}

model::RunDefaults run_defaults_from_flags(const Args& a) {
  model::RunDefaults d;
  if (a.has("native-width")) d.input_width = a.i("native-width");
  if (a.has("default-chunk")) d.chunk = a.i("default-chunk");
  if (a.has("default-overlap")) d.overlap = a.i("default-overlap");
  if (a.has("default-conf")) d.conf = a.f("default-conf");
  return d;
}

std::string describe_run_defaults(const model::RunDefaults& d) {
  std::string s;
  for (const auto& kv : model::run_defaults_kv(d)) s += (s.empty() ? "" : ", ") + kv.first + " " + kv.second;
  return s.empty() ? "none" : s;
}

}  // namespace ffvo::cli
