#include "run_settings.h"

#include <cstdio>

namespace ffvo::cli {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

template <typename T, typename Get>
Chosen<T> choose(const Args& a, const char* flag, const std::optional<T>& from_model, T builtin, Get get) {
  if (a.has(flag)) return {get(flag), std::string("--") + flag};
  if (from_model) return {*from_model, "from the model"};
  return {builtin, "built-in default; the model names none"};
}

}  // namespace

std::string RunSettings::describe() const {
  return "width " + std::to_string(width.value) + " (" + width.from + "), chunk " +
         std::to_string(chunk.value) + " (" + chunk.from + "), overlap " + std::to_string(overlap.value) +
         " (" + overlap.from + "), conf " + num(conf.value) + " (" + conf.from + ")";
}

void declare_run_setting_flags(Args& a) {
  a.option("width", "", "network input width (multiple of 14); the height keeps the aspect (default: the model's, else 518)")
      .option("chunk", "", "frames per chunk (default: the model's, else 120)")
      .option("overlap", "", "frames shared by consecutive chunks, at most chunk/2 (default: the model's, else 60)")
      .option("conf", "", "map: keep pixels with sigmoid(confidence) above this (default: the model's, else 0.1)");
}

RunSettings resolve_run_settings(const Args& a, const model::RunDefaults& m) {
  auto gi = [&a](const char* f) { return a.i(f); };
  auto gf = [&a](const char* f) { return a.f(f); };
  RunSettings s;
  s.width = choose<int>(a, "width", m.input_width, kBuiltinWidth, gi);
  s.chunk = choose<int>(a, "chunk", m.chunk, kBuiltinChunk, gi);
  s.overlap = choose<int>(a, "overlap", m.overlap, kBuiltinOverlap, gi);
  s.conf = choose<double>(a, "conf", m.conf, kBuiltinConf, gf);
  return s;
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
