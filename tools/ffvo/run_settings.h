// The CLI's side of the run settings (network width, chunk, overlap, map confidence): the
// flags `ffvo run` and `ffvo bench` take (an absent flag leaves the choice to the model's
// defaults, then the built-ins: ffvo/model/run_settings.h), and the flags with which
// `ffvo convert` and `ffvo defaults` store a model's defaults in its blob.
#pragma once
#include <string>

#include "args.h"
#include "ffvo/model/run_defaults.h"
#include "ffvo/model/run_settings.h"

namespace ffvo::cli {

using model::kBuiltinChunk;
using model::kBuiltinConf;
using model::kBuiltinOverlap;
using model::kBuiltinWidth;

// Declares --width, --chunk, --overlap, --conf with an empty default (so that a given flag can
// be told from an absent one) and help that names the fallbacks.
void declare_run_setting_flags(Args& a);
// The flags that were given, named "--width" etc. in messages.
model::RunSettingsRequest run_settings_request(const Args& a);

// --native-width, --default-chunk, --default-overlap, --default-conf.
void declare_run_default_flags(Args& a);
model::RunDefaults run_defaults_from_flags(const Args& a);
std::string describe_run_defaults(const model::RunDefaults& d);  // "native_input_width 224, ..." or "none"

}  // namespace ffvo::cli
