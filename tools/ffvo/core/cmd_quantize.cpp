// ffvo quantize: per-layer quantization sensitivity report (docs/model.md).
#include <unistd.h>

#include <cstdio>
#include <memory>

#include "args.h"
#include "command.h"
#include "ffvo/model/convert.h"
#include "ffvo/model/preprocess.h"
#include "ffvo/model/sensitivity.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"

namespace ffvo::cli {

std::vector<std::string> split_list(const std::string& s);
model::ConvertOptions convert_options_from(const Args& a);

namespace {

// Removes a temporary blob however the command ends.
struct TempFile {
  std::string path;
  ~TempFile() { if (!path.empty()) ::unlink(path.c_str()); }
};

int cmd_quantize(int argc, char** argv) {
  Args a(
      "ffvo quantize IN.safetensors [--pose-decoder POSE.safetensors] --out REPORT.md\n"
      "              [--precision int8|bf16|f16] [FRAME.png ...] [--synthetic T --size WxH]\n"
      "Runs the f32 model and, at every GEMM, the same layer quantized as `ffvo convert` would\n"
      "store it; writes per-layer cosine / max error (and end-to-end output rows) as a table.");
  a.option("pose-decoder", "", "safetensors with the pose_decoder.* tensors");
  a.option("out", "", "report file (Markdown table; .tsv for tab-separated)");
  a.option("precision", "int8", "the precision to evaluate: int8, bf16 or f16");
  a.option("config", "", "flat model-config JSON file");
  a.option("keep-16bit", "", "int8: layer-name prefixes kept in bf16 (as ffvo convert)");
  a.option("synthetic", "2", "frames of synthetic input when no frame files are given");
  a.option("size", "518x154", "synthetic frame size WxH (multiples of the patch size)");
  a.option("tmp-dir", "", "where the temporary blobs go (default: next to --out)");
  int code = 0;
  if (!a.parse(argc, argv, &code)) return code;
  if (a.positional().empty() || a.str("out").empty()) {
    std::fprintf(stderr, "ffvo quantize: need a checkpoint and --out\n%s\n", a.help_text().c_str());
    return kExitUsage;
  }
  const std::string ckpt = a.positional()[0];
  model::ConvertOptions o = convert_options_from(a);
  if (o.precision == model::Precision::F32)
    throw Error("--precision f32: nothing to compare (choose int8, bf16 or f16)");
  std::string dir = a.str("tmp-dir");
  if (dir.empty()) {
    std::string out = a.str("out");
    size_t slash = out.rfind('/');
    dir = slash == std::string::npos ? "." : out.substr(0, slash);
  }
  const std::string stem = dir + "/.ffvo_quantize_" + std::to_string(::getpid());
  TempFile f32_blob{stem + "_f32.ffvo"}, q_blob{stem + "_q.ffvo"};
  model::ConvertOptions of = o;
  of.precision = model::Precision::F32;
  model::convert_checkpoint(ckpt, a.str("pose-decoder"), f32_blob.path, of);
  model::convert_checkpoint(ckpt, a.str("pose-decoder"), q_blob.path, o);

  model::Model ref(f32_blob.path);
  model::SensitivityInput in;
  if (a.positional().size() > 1) {
    std::vector<std::string> frames(a.positional().begin() + 1, a.positional().end());
    model::FrameBatch b = model::load_frames(frames, model::SizeRule::Width518, ref.requirements());
    in.frames = std::move(b.chw);
    in.t = b.count;
    in.width = b.size.width;
    in.height = b.size.height;
  } else {
    int w = 0, h = 0;
    if (std::sscanf(a.str("size").c_str(), "%dx%d", &w, &h) != 2 || w <= 0 || h <= 0)
      throw Error("--size: '" + a.str("size") + "' is not WxH");
    in = model::synthetic_frames(a.i("synthetic"), h, w);
  }
  quant::SensitivityReport rep = model::layer_sensitivity(ref, in, o.precision, o);
  model::ChunkOutput out_ref = ref.run(in.frames.data(), in.t, in.height, in.width);
  {
    model::Model low(q_blob.path);
    model::ChunkOutput out_q = low.run(in.frames.data(), in.t, in.height, in.width);
    model::add_output_rows(&rep, model::precision_name(o.precision), out_ref, out_q);
  }
  const std::string out = a.str("out");
  const bool tsv = out.size() > 4 && out.substr(out.size() - 4) == ".tsv";
  std::string text = tsv ? rep.tsv()
                         : "# Quantization sensitivity: " + ckpt + ", " +
                               model::precision_name(o.precision) + ", " + std::to_string(in.t) +
                               " frame(s) " + std::to_string(in.width) + "x" +
                               std::to_string(in.height) + "\n\n" + rep.table() + "\n";
  write_file_atomic(out, text);
  auto worst = rep.worst_first();
  std::printf("%s: %zu rows; most sensitive:", out.c_str(), rep.rows().size());
  for (size_t i = 0; i < worst.size() && i < 5; ++i)
    std::printf(" %s (cos %.6f)", rep.rows()[worst[i]].name.c_str(), rep.rows()[worst[i]].stats.cosine);
  std::printf("\n");
  return kExitOk;
}

}  // namespace

FFVO_COMMAND(quantize, "per-layer quantization sensitivity report", cmd_quantize);

}  // namespace ffvo::cli
