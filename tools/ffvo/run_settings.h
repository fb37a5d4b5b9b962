// Where `ffvo run` and `ffvo bench` take the network width, chunk, overlap and map confidence
// threshold from: a flag the user gave, else the model's own defaults (blob metadata,
// ffvo/model/run_defaults.h), else the built-in defaults of a model that names none. Each
// choice carries its origin so the command can say it ("width 224 (from the model)").
// Also the flags that `ffvo convert` and `ffvo defaults` use to store a model's defaults.
#pragma once
#include <string>

#include "args.h"
#include "ffvo/model/run_defaults.h"

namespace ffvo::cli {

// Built-in values for a blob without run defaults (the full-size pi3's settings).
constexpr int kBuiltinWidth = 518;
constexpr int kBuiltinChunk = 120;
constexpr int kBuiltinOverlap = 60;
constexpr double kBuiltinConf = 0.1;

template <typename T>
struct Chosen {
  T value{};
  std::string from;  // "--width", "the model", "built-in default"
};

struct RunSettings {
  Chosen<int> width, chunk, overlap;
  Chosen<double> conf;
  // "width 224 (from the model), chunk 24 (from the model), ..."
  std::string describe() const;
};

// Declares --width, --chunk, --overlap, --conf with an empty default (so that a given flag can
// be told from an absent one) and help that names the fallbacks.
void declare_run_setting_flags(Args& a);
// Flags win, then the blob's defaults, then the built-ins.
RunSettings resolve_run_settings(const Args& a, const model::RunDefaults& from_model);

// --native-width, --default-chunk, --default-overlap, --default-conf.
void declare_run_default_flags(Args& a);
model::RunDefaults run_defaults_from_flags(const Args& a);
std::string describe_run_defaults(const model::RunDefaults& d);  // "native_input_width 224, ..." or "none"

}  // namespace ffvo::cli
