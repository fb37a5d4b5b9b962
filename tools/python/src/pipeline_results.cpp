#include "pipeline_results.h"

#include <array>

#include "arrays.h"

namespace ffvo::python {

py::dict chunk_dict(const ChunkResult& r) {
  py::dict d;
  d["chunk"] = r.chunk;
  d["begin"] = r.begin;
  d["end"] = r.end;
  d["resumed"] = r.resumed;
  d["frames"] = take(std::vector<int64_t>(r.frames), {py::ssize_t(r.frames.size())});
  d["poses"] = poses_array(r.poses);
  d["final_frames"] = r.final_frames;
  d["inlier_fraction"] = r.inlier_fraction;
  d["rel_rmse"] = r.rel_rmse;
  d["flagged"] = r.flagged;
  d["flag_reason"] = r.flag_reason;
  d["network_s"] = r.network_s;
  d["store_s"] = r.store_s;
  d["align_s"] = r.align_s;
  d["latency_s"] = r.latency_s;
  return d;
}

py::dict result_dict(const PipelineResult& r) {
  py::dict d;
  d["poses"] = poses_array(r.poses.poses);
  d["odometry"] = poses_array(r.odometry.poses);
  d["timestamps"] = take(std::vector<double>(r.poses.timestamps), {py::ssize_t(r.poses.timestamps.size())});
  py::list sim3;
  for (const postopt::Sim3& S : r.chunk_to_world) sim3.append(py::make_tuple(S.s, matrix_array(S.R), vector_array(S.t)));
  d["chunk_to_world"] = sim3;
  // The report as postopt.json holds it, parsed by Python's own json (plain dicts and lists).
  d["report"] = py::module_::import("json").attr("loads")(r.report.dump());
  return d;
}

py::dict map_dict(FusedMap&& m) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "Vector3f must be three packed floats");
  static_assert(sizeof(std::array<uint8_t, 3>) == 3, "colours must be three packed bytes");
  const py::ssize_t n = py::ssize_t(m.cloud.size());
  py::dict d;
  // The vectors' element types are packed (asserted above), so each buffer is the (N, 3) array.
  d["points"] = take_as<float>(std::move(m.cloud.positions), {n, 3});
  const py::ssize_t ncol = py::ssize_t(m.cloud.colors.size());
  d["colors"] = take_as<uint8_t>(std::move(m.cloud.colors), {ncol, 3});
  const py::ssize_t nc = py::ssize_t(m.cloud.confidence.size()), nf = py::ssize_t(m.cloud.frame.size());
  d["confidence"] = take(std::move(m.cloud.confidence), {nc});
  d["frame"] = take(std::move(m.cloud.frame), {nf});
  d["voxel"] = m.voxel;
  d["voxels"] = m.voxels;
  d["frames"] = m.frames;
  d["memory_mib"] = m.memory_mib;
  return d;
}

py::dict settings_dict(const model::RunSettings& s) {
  auto one = [](const auto& c) {
    py::dict e;
    e["value"] = c.value;
    e["origin"] = c.from;
    return e;
  };
  py::dict d;
  d["width"] = one(s.width);
  d["chunk"] = one(s.chunk);
  d["overlap"] = one(s.overlap);
  d["conf"] = one(s.conf);
  return d;
}

py::dict stats_dict(const PipelineStats& s) {
  py::dict d;
  d["frames_pushed"] = s.frames_pushed;
  d["chunks_run"] = s.chunks_run;
  d["chunks_resumed"] = s.chunks_resumed;
  d["network_s"] = s.network_s;
  d["network_width"] = s.network_width;
  d["network_height"] = s.network_height;
  return d;
}

}  // namespace ffvo::python
