// Per-frame depth maps of a finished run (issue 18 §4): for every frame, the depth along the
// camera's z axis of the point map the run fused it from (its home chunk), in world units (the
// chunk's final Sim(3) scale applied: metres after --camera-height), with the confidence and the
// pinhole camera at the point-map resolution that turns depth back into points.
//
//   DIR/depth/NNNNNN.png    (metric runs) uint16 depth in millimetres, 0 = no depth
//   DIR/depth/NNNNNN.pfm    (otherwise) float32 depth in the run's units, 0 = no depth
//   DIR/depth/NNNNNN_conf.pfm  float32 confidence in [0, 1] (sigmoid of the network's logit)
//   DIR/depth/depth.json    format, units, scale, intrinsics at the depth resolution, frame names
//
// PFM is the Portable Float Map (a text header "Pf\nW H\n-1\n", then W x H little-endian
// float32 rows bottom to top), read by OpenCV's imread. "No depth" marks pixels below the run's
// --conf, with z <= 0, or beyond 65.535 m in the 16-bit PNG.
#pragma once
#include <string>

namespace ffvo::exporter {

struct DepthExportSummary {
  std::string dir;   // the depth folder written
  size_t frames = 0;
  bool metric = false;
  double valid_fraction = 0;  // pixels with a depth, over all frames
};

// Reads RUN (run_frames.json, intrinsics.json, chunks/) and writes OUT/depth (OUT defaults to
// RUN) into a temporary folder renamed into place. Refuses (ffvo::Error, nothing written) an OUT
// that holds another run, as the COLMAP export does.
DepthExportSummary write_depth_export(const std::string& run_dir, const std::string& out_dir);

}  // namespace ffvo::exporter
