// `ffvo export colmap RUN_DIR`: a finished run as a COLMAP sparse model (sparse/0), for
// Gaussian splatting, NeRF and bundle-adjustment tools. The model is built from the run's
// files alone (poses_kitti.txt, run_frames.json, intrinsics.json, chunks/), so it can be made
// again later with other options, e.g. known intrinsics or one camera per chunk.
#include <cstdio>

#include "args.h"
#include "command.h"
#include "ffvo/runtime/error.h"
#include "progress.h"
#include "depth_export.h"
#include "run_export.h"

namespace ffvo::cli {
namespace {

const char* kUsage =
    "usage: ffvo export colmap RUN_DIR [--out DIR] [options]\n"
    "       ffvo export depth RUN_DIR [--out DIR]\n\n"
    "Writes DIR/sparse/0/{cameras,images,points3D}.bin (DIR defaults to RUN_DIR): one PINHOLE\n"
    "camera for the drive (or one per chunk), every frame as an image named as its input file,\n"
    "and a grid of the network's confident points with their colours, each observed at the pixel\n"
    "it was predicted at. Image names are relative to the input image folder (printed).\n"
    "depth: DIR/depth/ with every frame's depth at the point-map resolution (16-bit PNG in mm for\n"
    "a metric run, else float32 PFM), its confidence (PFM) and depth.json (intrinsics, frames).\n\n"
    "examples:\n"
    "  ffvo export colmap out/seq --colmap-text\n"
    "  ffvo export colmap out/seq --out out/seq_colmap --intrinsics seq/calib.txt\n"
    "  ffvo export depth out/seq";

int cmd_export(int argc, char** argv) {
  Args a(kUsage);
  a.option("out", "", "folder to write sparse/0 into (default: RUN_DIR)")
      .option("intrinsics", "", "fx,fy,cx,cy (OpenCV pixel convention, input resolution) or a KITTI calib.txt")
      .option("camera-per", "drive", "drive | chunk: one camera for the drive or one per chunk")
      .option("point-stride", "4", "every n-th point-map pixel in x and y becomes a 3-D point")
      .flag("colmap-text", "also write cameras.txt, images.txt, points3D.txt")
      .flag("no-edge-filter", "keep points on depth / normal edges")
      .flag("quiet", "no info messages");
  int code = 0;
  if (!a.parse(argc, argv, &code)) return code;
  if (a.positional().size() != 2 || (a.positional()[0] != "colmap" && a.positional()[0] != "depth")) {
    std::fprintf(stderr, "error: need `colmap RUN_DIR` or `depth RUN_DIR`\n\n%s", a.help_text().c_str());
    return kExitUsage;
  }
  set_log_level(a.has("quiet") ? LogLevel::Quiet : LogLevel::Info);
  const std::string run = a.positional()[1], out = a.str("out").empty() ? run : a.str("out");
  if (a.positional()[0] == "depth") {
    exporter::DepthExportSummary d = exporter::write_depth_export(run, out);
    log_info("depth maps: %s (%zu frames, %s, %.1f %% of pixels with a depth)", d.dir.c_str(), d.frames,
             d.metric ? "16-bit PNG, mm" : "float32 PFM, run units", 100.0 * d.valid_fraction);
    return kExitOk;
  }
  if (a.str("camera-per") != "drive" && a.str("camera-per") != "chunk")
    throw Error("--camera-per: '" + a.str("camera-per") + "' is not drive or chunk");
  exporter::ColmapExportOptions o;
  o.per_chunk_cameras = a.str("camera-per") == "chunk";
  o.point_stride = a.i("point-stride");
  o.text = a.has("colmap-text");
  o.edge_filter = !a.has("no-edge-filter");
  exporter::RunFrames rf = exporter::read_run_frames(run + "/run_frames.json");
  exporter::Intrinsics given;
  if (!a.str("intrinsics").empty())
    given = exporter::parse_intrinsics(a.str("intrinsics"), rf.input_width, rf.input_height);
  exporter::ColmapModel m = exporter::build_colmap_model(run, o, a.str("intrinsics").empty() ? nullptr : &given);
  std::string dir = exporter::write_colmap_export(m, run, out, o.text);
  log_info("COLMAP model: %s (%zu camera(s), %zu images, %zu points); images in %s", dir.c_str(), m.cameras.size(),
           m.images.size(), m.points.size(), rf.image_dir.empty() ? "(video: extract the frames)" : rf.image_dir.c_str());
  return kExitOk;
}

}  // namespace
}  // namespace ffvo::cli

FFVO_COMMAND(export, "a finished run as a COLMAP sparse model or depth maps (export colmap|depth RUN_DIR)", ffvo::cli::cmd_export);
