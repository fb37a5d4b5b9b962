#include "ffvo/model/run_settings.h"

#include <cstdio>

#include "ffvo/runtime/error.h"

namespace ffvo::model {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

template <typename T>
Chosen<T> choose(const std::optional<T>& given, const std::string& given_name, const std::optional<T>& from_model,
                 T builtin) {
  if (given) return {*given, given_name};
  if (from_model) return {*from_model, "from the model"};
  return {builtin, "built-in default; the model names none"};
}

template <typename T>
std::string said(const char* what, const Chosen<T>& c, const std::string& value) {
  return std::string(what) + " " + value + " (" + c.from + ")";
}

}  // namespace

std::string RunSettings::describe() const {
  return said("width", width, std::to_string(width.value)) + ", " + said("chunk", chunk, std::to_string(chunk.value)) +
         ", " + said("overlap", overlap, std::to_string(overlap.value)) + ", " + said("conf", conf, num(conf.value));
}

RunSettings resolve_run_settings(const RunSettingsRequest& g, const RunDefaults& m, int patch) {
  RunSettings s;
  s.width = choose<int>(g.width, g.given_prefix + "width", m.input_width, kBuiltinWidth);
  s.chunk = choose<int>(g.chunk, g.given_prefix + "chunk", m.chunk, kBuiltinChunk);
  s.overlap = choose<int>(g.overlap, g.given_prefix + "overlap", m.overlap, kBuiltinOverlap);
  s.conf = choose<double>(g.conf, g.given_prefix + "conf", m.conf, kBuiltinConf);
  if (s.width.value < 1 || (patch > 0 && s.width.value % patch != 0))
    throw Error(said("width", s.width, std::to_string(s.width.value)) + " is not a positive multiple of the patch size " +
                std::to_string(patch));
  if (s.chunk.value < 2) throw Error(said("chunk", s.chunk, std::to_string(s.chunk.value)) + " must be at least 2");
  if (s.overlap.value < 1 || s.overlap.value > s.chunk.value / 2)
    throw Error(said("overlap", s.overlap, std::to_string(s.overlap.value)) + " must be 1 .. chunk/2 = " +
                std::to_string(s.chunk.value / 2) + " (chunk " + std::to_string(s.chunk.value) + ", " + s.chunk.from + ")");
  if (!(s.conf.value >= 0.0 && s.conf.value < 1.0))
    throw Error(said("conf", s.conf, num(s.conf.value)) + " is outside [0, 1)");
  return s;
}

}  // namespace ffvo::model
