#include "run_outputs.h"

#include "ffvo/postopt/metrics.h"
#include "ffvo/runtime/error.h"
#include "ffvo/viewer/camera.h"
#include "ffvo/viewer/image.h"
#include "ffvo/viewer/offscreen.h"

namespace ffvo::cli {

postopt::Trajectory select_ground_truth(const postopt::Trajectory& gt, const std::vector<int64_t>& gt_index,
                                        const std::string& gt_path) {
  postopt::Trajectory out;
  for (int64_t i : gt_index) {
    if (i >= int64_t(gt.size()))
      throw file_error(gt_path, "has " + std::to_string(gt.size()) + " poses but the input has frame " +
                                    std::to_string(i));
    out.poses.push_back(gt.poses[size_t(i)]);
    if (gt.has_timestamps()) out.timestamps.push_back(gt.timestamps[size_t(i)]);
  }
  return out;
}

Json trajectory_metrics(const postopt::Trajectory& est, const postopt::Trajectory& gt) {
  using namespace postopt;
  Json m = Json::object();
  Sim3 S = alignment_transform(est, gt, Alignment::kSim3);
  Trajectory aligned = apply_alignment(est, S);
  m["ate_sim3_m"] = error_stats_json(error_stats(ape_errors(gt, aligned, PoseRelation::kTranslation)));
  m["sim3_scale"] = S.s;
  if (est.size() > 1) {
    IdPairs pairs = rpe_pairs(aligned, 1, DeltaUnit::kFrames, false);
    m["rpe_trans_m_delta1"] = error_stats_json(error_stats(rpe_errors(gt, aligned, pairs, PoseRelation::kTranslation)));
    m["rpe_rot_deg_delta1"] = error_stats_json(error_stats(rpe_errors(gt, aligned, pairs, PoseRelation::kRotationAngleDeg)));
  }
  m["gt_path_length_m"] = path_length(gt);
  m["frames"] = (unsigned long long)est.size();
  return m;
}

void render_top_down(const std::string& path, const map::Cloud& cloud, const postopt::Trajectory& est,
                     const postopt::Trajectory* gt, const postopt::Sim3& to_gt, int width, int height,
                     bool metric) {
  std::vector<float> xyz(cloud.size() * 3);
  for (size_t i = 0; i < cloud.size(); ++i) {
    Eigen::Vector3d p = to_gt * cloud.positions[i].cast<double>();
    for (int c = 0; c < 3; ++c) xyz[i * 3 + size_t(c)] = float(p[c]);
  }
  std::vector<uint8_t> rgb;
  for (const auto& c : cloud.colors) rgb.insert(rgb.end(), c.begin(), c.end());
  auto arrays = [](const postopt::Trajectory& t, const postopt::Sim3& S, std::vector<double>* pos,
                   std::vector<double>* rot) {
    for (const auto& p : t.poses) {
      Eigen::Isometry3d q = S.apply_to_pose(p);
      for (int c = 0; c < 3; ++c) pos->push_back(q.translation()[c]);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) rot->push_back(q.linear()(r, c));
    }
  };
  std::vector<double> ep, er, gp, gr;
  arrays(est, to_gt, &ep, &er);
  viewer::Scene scene;
  scene.points.count = cloud.size();
  scene.points.xyz = xyz.data();
  scene.points.rgb = rgb.size() == xyz.size() ? rgb.data() : nullptr;
  scene.points.confidence = cloud.confidence.size() == cloud.size() ? cloud.confidence.data() : nullptr;
  viewer::TrajectoryView te;
  te.count = est.size();
  te.positions = ep.data();
  te.rotations = er.data();
  te.rgb = viewer::kEstimateColour;
  te.label = "ESTIMATE";
  scene.trajectories.push_back(te);
  if (gt) {
    arrays(*gt, postopt::Sim3::identity(), &gp, &gr);
    viewer::TrajectoryView tg;
    tg.count = gt->size();
    tg.positions = gp.data();
    tg.rotations = gr.data();
    tg.rgb = viewer::kGroundTruthColour;
    tg.label = "GROUND TRUTH";
    scene.trajectories.push_back(tg);
  }
  scene.up = viewer::up_from_rotations(scene.trajectories[gt ? 1 : 0], scene.up);
  // Frame the view on the trajectories (with room around them for the map), not on the whole
  // cloud: a few far points (sky leaking through the confidence filter) would otherwise shrink
  // the drive to a dot.
  viewer::TopDownSpec spec;
  spec.up = scene.up;
  viewer::Scene path_only = scene;
  path_only.points = viewer::PointsView();
  viewer::Camera fit = viewer::top_down_camera(path_only, spec, width, height);
  spec.fit = false;
  spec.centre = fit.centre;
  spec.metres_per_pixel = fit.metres_per_pixel * 1.25;
  viewer::Camera cam = viewer::top_down_camera(scene, spec, width, height);
  viewer::RenderOptions ro;
  ro.point_size = 2.0f;
  ro.metric = metric;
  viewer::Image img = viewer::render_offscreen(scene, cam, ro);
  viewer::write_png(path, img);
}

}  // namespace ffvo::cli
