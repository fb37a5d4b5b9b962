// The four run settings (network input width, chunk, overlap, map confidence threshold) and
// where each comes from: what the caller set, else the model's own defaults (blob metadata,
// ffvo/model/run_defaults.h), else the built-ins of a model that names none. Each choice keeps
// its origin so that a front end can say it ("width 224 (from the model)"): a user who runs
// the shipped 224-wide model at the full-size default of 518 is told, not left guessing.
#pragma once
#include <optional>
#include <string>

#include "ffvo/model/run_defaults.h"

namespace ffvo::model {

// Built-in values for a blob without run defaults (the full-size pi3's settings).
constexpr int kBuiltinWidth = 518;
constexpr int kBuiltinChunk = 120;
constexpr int kBuiltinOverlap = 60;
constexpr double kBuiltinConf = 0.1;

struct RunSettingsRequest {
  std::optional<int> width;     // multiple of the model's patch (14)
  std::optional<int> chunk;     // frames per chunk, >= 2
  std::optional<int> overlap;   // frames shared by consecutive chunks, 1 .. chunk / 2
  std::optional<double> conf;   // keep map pixels with sigmoid(confidence) above it, [0, 1)
  // How a set value is named in messages: prefix + "width" ("--width" for the CLI).
  std::string given_prefix = "option ";
};

template <typename T>
struct Chosen {
  T value{};
  std::string from;  // "--width", "from the model", "built-in default; the model names none"
};

struct RunSettings {
  Chosen<int> width, chunk, overlap;
  Chosen<double> conf;
  // "width 224 (from the model), chunk 24 (from the model), ..."
  std::string describe() const;
};

// Set values win, then the model's, then the built-ins; the result is range-checked (throws
// ffvo::Error naming the setting and where it came from). `patch` > 0 also checks the width.
RunSettings resolve_run_settings(const RunSettingsRequest& given, const RunDefaults& from_model,
                                 int patch = 0);

}  // namespace ffvo::model
