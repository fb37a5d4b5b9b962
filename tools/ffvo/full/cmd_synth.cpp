// ffvo synth: procedural driving sequences (KITTI-like folders) for training and tests.
#include <unistd.h>

#include <cstdio>
#include <string>

#include "args.h"
#include "command.h"
#include "ffvo/runtime/error.h"
#include "ffvo/synth/sequence.h"
#include "ffvo/viewer/offscreen_context.h"

namespace ffvo::cli {

namespace {

int cmd_synth(int argc, char** argv) {
  Args a(
      "usage: ffvo synth --out DIR [options]\n"
      "Renders a synthetic driving sequence (image_2/, depth/, sky/, calib.txt, poses.txt,\n"
      "times.txt, synth.txt; see docs/synth.md) into DIR, or with --batch N the sequences\n"
      "DIR/seq_000 ... DIR/seq_<N-1> with seeds seed, seed+1, ...");
  a.option("out", "", "output folder (written as DIR.partial, renamed when complete)")
      .option("seed", "0", "random seed (non-negative integer)")
      .option("split", "train", "train or test: disjoint seed streams and colour palettes")
      .option("frames", "200", "number of frames")
      .option("width", "640", "image width in pixels")
      .option("height", "192", "image height in pixels")
      .option("fps", "10", "frame rate")
      .option("hfov", "82", "horizontal field of view in degrees")
      .option("route", "", "straight, loop or city (default: drawn from the seed; cycled in a batch); for the loop\n"
              "evaluation also figure8, blocks, return, repeated, palette (docs/synth.md)")
      .option("supersample", "3", "samples per pixel along each axis (odd: 1, 3, 5)")
      .option("max-depth", "200", "depth beyond this many metres is written as 0")
      .option("batch", "", "write this many sequences under --out")
      .flag("overwrite", "replace existing synth sequences");
  int code = 0;
  if (!a.parse(argc, argv, &code)) return code;
  if (!a.positional().empty()) throw Error("synth: unexpected argument '" + a.positional()[0] + "'");

  synth::SequenceOptions o;
  o.out = a.str("out");
  if (o.out.empty()) throw Error("synth: --out DIR is required");
  while (o.out.size() > 1 && o.out.back() == '/') o.out.pop_back();
  const int seed = a.i("seed");
  if (seed < 0) throw Error("synth: --seed must be non-negative");
  o.seed = uint64_t(seed);
  const std::string split = a.str("split");
  if (split != "train" && split != "test") throw Error("synth: --split must be train or test, not '" + split + "'");
  o.split = split == "train" ? synth::Split::kTrain : synth::Split::kTest;
  o.frames = a.i("frames");
  o.width = a.i("width");
  o.height = a.i("height");
  o.fps = a.f("fps");
  o.hfov_deg = a.f("hfov");
  if (!a.str("route").empty()) {
    o.route = synth::parse_route_kind(a.str("route"));
    o.route_given = true;
  }
  o.supersample = a.i("supersample");
  o.max_depth = a.f("max-depth");
  o.overwrite = a.has("overwrite");
  synth::validate(o);

  // Progress only on a terminal: logs and pipes get the final summary line alone.
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  gl::OffscreenContext ctx;
  if (a.has("batch")) {
    const int n = a.i("batch");
    synth::generate_batch(ctx, o, n, [&](int seq, int count, int done, int total) {
      if (tty) std::fprintf(stderr, "\rsynth: sequence %d/%d frame %d/%d   ", seq + 1, count, done, total);
    });
    if (tty) std::fputc('\n', stderr);
    std::printf("synth: %d sequences in %s\n", n, o.out.c_str());
    return kExitOk;
  }
  auto st = synth::generate_sequence(ctx, o, [&](int done, int total) {
    if (tty) std::fprintf(stderr, "\rsynth: frame %d/%d   ", done, total);
  });
  if (tty) std::fputc('\n', stderr);
  std::printf("synth: %s: %d frames %dx%d, route %s, %.0f m, %zu triangles, %.1f frames/s (render %.1f)\n",
              o.out.c_str(), o.frames, o.width, o.height, synth::route_kind_name(st.route), st.path_length_m,
              st.triangles, o.frames / st.seconds_total, o.frames / st.seconds_render);
  return kExitOk;
}

}  // namespace

FFVO_COMMAND(synth, "render a synthetic driving sequence (KITTI-like folder)", cmd_synth);

}  // namespace ffvo::cli
