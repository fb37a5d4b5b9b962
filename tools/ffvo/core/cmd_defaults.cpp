// ffvo defaults: shows, or sets, the run defaults a blob carries (native input width, chunk,
// overlap, map confidence threshold; ffvo/model/run_defaults.h). Setting rewrites the blob's
// metadata only: every tensor is carried over byte for byte (quant/blob_rewrite.h), written to a
// temporary name and renamed, so the blob is never half-written.
#include <cstdio>

#include "args.h"
#include "command.h"
#include "ffvo/model/run_defaults.h"
#include "ffvo/quant/blob_rewrite.h"
#include "ffvo/runtime/blob.h"
#include "ffvo/runtime/error.h"
#include "run_settings.h"

namespace ffvo::cli {
namespace {

int cmd_defaults(int argc, char** argv) {
  Args a(
      "ffvo defaults MODEL.ffvo [--native-width W] [--default-chunk C] [--default-overlap O]\n"
      "             [--default-conf X] [--out NEW.ffvo]\n"
      "Prints the run defaults stored in a blob (what `ffvo run` uses when its --width, --chunk,\n"
      "--overlap, --conf are not given). With any --native-width / --default-* flag, stores them\n"
      "(the others the blob has are kept) and rewrites the blob's metadata in place, or into --out;\n"
      "the weights are copied byte for byte.\n"
      "example:\n"
      "  ffvo defaults models/ffvo_small_int8.ffvo --native-width 224 --default-chunk 24 \\\n"
      "      --default-overlap 12 --default-conf 0.03");
  declare_run_default_flags(a);
  a.option("out", "", "write the updated blob here instead of replacing MODEL.ffvo");
  int code = 0;
  if (!a.parse(argc, argv, &code)) return code;
  if (a.positional().size() != 1) {
    std::fprintf(stderr, "ffvo defaults: need exactly one MODEL.ffvo\n%s\n", a.help_text().c_str());
    return kExitUsage;
  }
  const std::string path = a.positional()[0];
  const model::RunDefaults given = run_defaults_from_flags(a);
  model::RunDefaults now;
  int patch = 0;
  {
    Blob blob(path);
    now = model::read_run_defaults(blob);
    if (blob.find_meta(kBlobKeyConfig)) {
      const Json cfg = blob.meta_json(kBlobKeyConfig);  // held: find() points into it
      const Json* p = cfg.find("patch_size");
      if (p && p->is_number()) patch = int(p->as_number());
    }
  }
  if (!given.any()) {
    if (a.has("out")) throw Error("--out: nothing to store (give --native-width or a --default-* flag)");
    std::printf("%s: run defaults: %s\n", path.c_str(), describe_run_defaults(now).c_str());
    return kExitOk;
  }
  const model::RunDefaults merged = model::merge_run_defaults(given, now);
  model::check_run_defaults(merged, path, patch);
  const std::string out = a.has("out") ? a.str("out") : path;
  quant::rewrite_blob_metadata(path, out, model::run_defaults_kv(merged));
  std::printf("%s: run defaults: %s\n", out.c_str(), describe_run_defaults(merged).c_str());
  return kExitOk;
}

}  // namespace

FFVO_COMMAND(defaults, "show or set the run defaults a blob carries (width, chunk, overlap, conf)", cmd_defaults);

}  // namespace ffvo::cli
