// Streaming chunk alignment, loop closure and pose-graph solve.
#include "ffvo/postopt/post_optimizer.h"

#include "chunk_geometry.h"
#include "ffvo/postopt/camera_align.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <map>
#include <set>

#include "ffvo/runtime/error.h"

namespace ffvo::postopt {
namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Distance of slot f from the nearer end of a chunk of n frames (bigger = more central).
double centrality(size_t f, size_t n) { return std::min(double(f), double(n - 1 - f)); }

Json sim3_json(const Sim3& S) {
  Json j = Json::object();
  j["s"] = S.s;
  Json R = Json::array(), t = Json::array();
  for (int i = 0; i < 3; ++i) {
    Json row = Json::array();
    for (int k = 0; k < 3; ++k) row.push_back(S.R(i, k));
    R.push_back(row);
    t.push_back(S.t(i));
  }
  j["R"] = R;
  j["t"] = t;
  return j;
}

}  // namespace

PostOptimizer::PostOptimizer(PostoptOptions opt, ChunkLoader loader, LoopRunner runner)
    : opt_(opt), loader_(std::move(loader)), runner_(std::move(runner)) {}

void PostOptimizer::add_chunk(const ChunkData& c) {
  if (finished_) throw Error("postopt: add_chunk after finish");
  if (c.kind != ChunkKind::kSequential || c.id != int64_t(chunks_.size()))
    throw Error("postopt: expected sequential chunk " + std::to_string(chunks_.size()) + ", got " +
                chunk_kind_name(c.kind) + " " + std::to_string(c.id));
  c.validate("chunk " + std::to_string(c.id));
  if (c.points.empty() || c.conf_logits.empty())
    throw Error("postopt: chunk " + std::to_string(c.id) + " lacks point maps or confidences");
  if (dim_ == 0) dim_ = c.feature_dim;
  if (c.feature_dim != dim_)
    throw Error("postopt: chunk " + std::to_string(c.id) + " has feature dimension " +
                std::to_string(c.feature_dim) + ", earlier chunks " + std::to_string(dim_));
  double t0 = now_s();
  Node n{c.id, c.frames, c.poses, 1.0, Eigen::Vector3d::Zero()};
  // The chunk's natural length: median distance of its points from their cameras (every 8th of
  // its frames); its extent: RMS camera distance from the centroid, at least that length.
  {
    std::vector<size_t> slots;
    for (size_t f = 0; f < c.n_frames(); f += std::max<size_t>(1, c.n_frames() / 8)) slots.push_back(f);
    const double depth = median_point_distance(c, slots);
    n.length = std::max(centre_spread(c.poses, &n.centre), depth);
    if (!(n.length > 0)) n.length = 1.0;
  }
  if (chunks_.empty()) {
    odom_.push_back(Sim3::identity());
  } else {
    // Frames of the previous chunk inside this one's span that this one lacks.
    size_t expected = 0, shared = 0;
    for (int64_t f : prev_.frames)
      if (f >= c.frames.front() && f <= c.frames.back()) {
        ++expected;
        shared += std::binary_search(c.frames.begin(), c.frames.end(), f);
      }
    if (shared < expected)
      report_.bad_chunks.push_back({c.id, "overlap with chunk " + std::to_string(c.id - 1) + " has " +
                                              std::to_string(shared) + " of " + std::to_string(expected) + " frames"});
    AlignResult r = align_chunks_auto(prev_, c, opt_.align);  // c coords -> prev coords
    report_.sequential.push_back(r);
    if (r.inlier_fraction < opt_.bad_inlier_fraction || r.rel_rmse > opt_.bad_rel_rmse) {
      char b[160];
      std::snprintf(b, sizeof b, "alignment to chunk %lld: %.0f %% inliers, relative RMS %.3f", (long long)(c.id - 1),
                    100 * r.inlier_fraction, r.rel_rmse);
      report_.bad_chunks.push_back({c.id, b});
    }
    odom_.push_back(odom_.back() * r.S);
    PoseGraphEdge e;
    e.i = int(c.id);
    e.j = int(c.id - 1);
    e.Z = r.S;
    e.sigma = std::max(opt_.sigma_floor, opt_.sigma_per_residual * r.rel_rmse);
    e.length_i = n.length;
    e.centre_i = n.centre;
    edges_.push_back(e);
  }
  // Frame ownership: the chunk in which the frame sits most centrally.
  int64_t max_frame = c.frames.back();
  if (owner_.size() <= size_t(max_frame)) {
    owner_.resize(size_t(max_frame) + 1, -1);
    features_.resize(owner_.size() * size_t(dim_), 0.f);
  }
  for (size_t f = 0; f < c.n_frames(); ++f) {
    int64_t fr = c.frames[f];
    int& o = owner_[size_t(fr)];
    bool take = o < 0;
    if (!take) {
      const Node& on = chunks_[size_t(o)];
      size_t slot = size_t(std::lower_bound(on.frames.begin(), on.frames.end(), fr) - on.frames.begin());
      take = centrality(f, c.n_frames()) > centrality(slot, on.frames.size());
    }
    if (take) {
      o = int(c.id);
      std::copy(c.features.begin() + long(f) * dim_, c.features.begin() + long(f + 1) * dim_,
                features_.begin() + long(fr) * dim_);
    }
  }
  chunks_.push_back(std::move(n));
  // Chunk k+1 never overlaps chunk k-1 (overlap <= size/2), so once chunk k is in, the frames
  // chunk k-1 owns are final (for the odometry; loops may still move them in finish()).
  if (final_frames_ && chunks_.size() >= 2) {
    const Node& p = chunks_[chunks_.size() - 2];
    std::vector<int64_t> fr;
    std::vector<Eigen::Isometry3d> ps;
    for (size_t slot = 0; slot < p.frames.size(); ++slot)
      if (owner_[size_t(p.frames[slot])] == int(p.id)) {
        fr.push_back(p.frames[slot]);
        ps.push_back(odom_[size_t(p.id)].apply_to_pose(p.poses[slot]));
      }
    if (!fr.empty()) final_frames_(fr, ps);
  }
  prev_ = c;  // the only chunk kept whole
  report_.seconds_align += now_s() - t0;
}

void PostOptimizer::add_loop_candidates(const std::vector<LoopCandidate>& c) {
  extra_.insert(extra_.end(), c.begin(), c.end());
}

int PostOptimizer::owner_of(int64_t frame) const {
  if (frame < 0 || size_t(frame) >= owner_.size() || owner_[size_t(frame)] < 0)
    throw Error("postopt: frame " + std::to_string(frame) + " is in no chunk");
  return owner_[size_t(frame)];
}

void PostOptimizer::verify_loops(std::vector<PoseGraphEdge>* edges, std::vector<LoopRecord>* records) const {
  std::vector<int64_t> frames;
  std::vector<float> feats;
  for (size_t f = 0; f < owner_.size(); ++f)
    if (owner_[f] >= 0) {
      frames.push_back(int64_t(f));
      feats.insert(feats.end(), features_.begin() + long(f) * dim_, features_.begin() + long(f + 1) * dim_);
    }
  std::vector<LoopCandidate> cand = detect_loops(feats, dim_, frames, opt_.detect);
  size_t n_detected = cand.size();
  cand.insert(cand.end(), extra_.begin(), extra_.end());
  std::set<std::pair<int, int>> used;  // one loop edge per chunk pair (the most similar)
  Trajectory odo = poses_with(odom_);
  std::vector<double> path(odo.size(), 0.0);
  for (size_t i = 1; i < odo.size(); ++i) path[i] = path[i - 1] + (odo.position(i) - odo.position(i - 1)).norm();
  for (size_t k = 0; k < cand.size(); ++k) {
    LoopRecord rec;
    rec.cand = cand[k];
    rec.injected = k >= n_detected;
    rec.chunk_a = owner_of(cand[k].later);
    rec.chunk_b = owner_of(cand[k].earlier);
    auto done = [&](const std::string& v) {
      rec.verdict = v;
      records->push_back(rec);
    };
    if (std::abs(rec.chunk_a - rec.chunk_b) <= 1) { done("skipped: same or adjacent chunks"); continue; }
    if (used.count({rec.chunk_a, rec.chunk_b})) { done("skipped: chunk pair already has a loop"); continue; }
    ChunkData A = loader_(rec.chunk_a), B = loader_(rec.chunk_b);
    std::vector<int64_t> wa = window_around(A.frames, cand[k].later, opt_.verify.window);
    std::vector<int64_t> wb = window_around(B.frames, cand[k].earlier, opt_.verify.window);
    std::vector<int64_t> req = wa;
    req.insert(req.end(), wb.begin(), wb.end());
    std::optional<ChunkData> L = runner_ ? runner_(req) : std::nullopt;
    if (!L) { done("skipped: no loop chunk for these frames"); continue; }
    LoopMeasurement m;
    try {
      m = measure_loop(A, B, *L, wa, wb, opt_.align, opt_.verify);
    } catch (const Error& e) {
      done(std::string("rejected: ") + e.what());
      continue;
    }
    rec.cross = m.cross;
    rec.inlier_a = m.a.inlier_fraction;
    rec.inlier_b = m.b.inlier_fraction;
    const auto& v = opt_.verify;
    if (m.a.inlier_fraction < v.min_inlier_fraction || m.b.inlier_fraction < v.min_inlier_fraction ||
        m.a.rel_rmse > v.max_rel_rmse || m.b.rel_rmse > v.max_rel_rmse) {
      done("rejected: poor alignment of the loop chunk to its chunks");
      continue;
    }
    if (m.cross < v.min_cross_consistency) {
      done(m.cross < 0 ? "rejected: the two ends are not co-visible in the loop chunk"
                       : "rejected: cross-end geometry disagrees (" + std::to_string(m.cross) + ")");
      continue;
    }
    // Drift gate: what the loop asks for vs what odometry drift could explain.
    Sim3 C = odom_[size_t(rec.chunk_b)].inverse() * odom_[size_t(rec.chunk_a)];  // a -> b, odometry
    Sim3 E = m.Z.inverse() * C;
    const Node& na = chunks_[size_t(rec.chunk_a)];
    size_t sa = size_t(std::lower_bound(na.frames.begin(), na.frames.end(), cand[k].later) - na.frames.begin());
    Eigen::Vector3d pa = na.poses[sa].translation();
    Eigen::Vector3d p_odo = odom_[size_t(rec.chunk_a)] * pa;
    Eigen::Vector3d p_loop = odom_[size_t(rec.chunk_b)] * (m.Z * pa);
    double between = std::abs(path[size_t(cand[k].later)] - path[size_t(cand[k].earlier)]);
    rec.correction_rel = (p_odo - p_loop).norm() / std::max(between, 1e-9);
    if (rec.correction_rel > v.max_correction_rel || std::abs(std::log(E.s)) > v.max_log_scale_correction ||
        rotation_angle(E.R) * 180.0 / M_PI > v.max_rotation_correction_deg) {
      done("rejected: correction beyond plausible drift");
      continue;
    }
    PoseGraphEdge e;
    e.i = rec.chunk_a;
    e.j = rec.chunk_b;
    e.Z = m.Z;
    e.sigma = std::max(opt_.sigma_floor, opt_.sigma_per_residual * std::hypot(m.a.rel_rmse, m.b.rel_rmse));
    e.length_i = na.length;
    e.centre_i = na.centre;
    e.is_loop = true;
    rec.edge = int(edges->size());
    edges->push_back(e);
    used.insert({rec.chunk_a, rec.chunk_b});
    done("accepted");
  }
}

const PostoptReport& PostOptimizer::finish() {
  if (finished_) return report_;
  if (chunks_.empty()) throw Error("postopt: no chunks");
  finished_ = true;
  if (final_frames_) {  // the last chunk's frames are final now (odometry)
    const Node& p = chunks_.back();
    std::vector<int64_t> fr;
    std::vector<Eigen::Isometry3d> ps;
    for (size_t slot = 0; slot < p.frames.size(); ++slot)
      if (owner_[size_t(p.frames[slot])] == int(p.id)) {
        fr.push_back(p.frames[slot]);
        ps.push_back(odom_[size_t(p.id)].apply_to_pose(p.poses[slot]));
      }
    if (!fr.empty()) final_frames_(fr, ps);
  }
  report_.n_chunks = chunks_.size();
  report_.n_frames = owner_.size();
  for (size_t f = 0; f < owner_.size(); ++f)
    if (owner_[f] < 0) throw Error("postopt: frame " + std::to_string(f) + " is in no chunk (gap in the chunk sequence)");
  nodes_ = odom_;
  double t0 = now_s();
  if (opt_.loops && chunks_.size() > 2) verify_loops(&edges_, &report_.loops);
  report_.seconds_loops = now_s() - t0;
  t0 = now_s();
  bool any_loop = false;
  for (const auto& e : edges_) any_loop |= e.is_loop;
  if (any_loop) {
    report_.graph = optimize_pose_graph(nodes_, edges_, opt_.graph);
    for (size_t r : report_.graph.rejected)
      for (auto& l : report_.loops)
        if (l.edge == int(r)) l.verdict = "rejected: inconsistent in the pose graph";
  }
  report_.seconds_graph = now_s() - t0;
  return report_;
}

LiveLoops PostOptimizer::live_loops() const {
  LiveLoops out;
  out.chunks = chunks_.size();
  out.chunk_to_world = odom_;
  if (chunks_.empty()) return out;
  std::vector<PoseGraphEdge> edges = edges_;
  if (opt_.loops && chunks_.size() > 2) verify_loops(&edges, &out.loops);
  bool any_loop = false;
  for (const auto& e : edges) any_loop |= e.is_loop;
  if (any_loop) {
    out.graph = optimize_pose_graph(out.chunk_to_world, edges, opt_.graph);
    for (size_t r : out.graph.rejected)
      for (auto& l : out.loops)
        if (l.edge == int(r)) l.verdict = "rejected: inconsistent in the pose graph";
  }
  for (const auto& l : out.loops) out.accepted += l.verdict == "accepted";
  out.poses = poses_with(out.chunk_to_world);
  return out;
}

Trajectory PostOptimizer::poses_with(const std::vector<Sim3>& T) const {
  Trajectory t;
  t.poses.resize(owner_.size(), Eigen::Isometry3d::Identity());
  for (size_t f = 0; f < owner_.size(); ++f) {
    int o = owner_[f];
    if (o < 0) continue;
    const Node& n = chunks_[size_t(o)];
    size_t slot = size_t(std::lower_bound(n.frames.begin(), n.frames.end(), int64_t(f)) - n.frames.begin());
    t.poses[f] = T[size_t(o)].apply_to_pose(n.poses[slot]);
  }
  return t;
}

Trajectory PostOptimizer::frame_poses() const { return poses_with(nodes_.empty() ? odom_ : nodes_); }
Trajectory PostOptimizer::odometry_poses() const { return poses_with(odom_); }

Json PostoptReport::to_json() const {
  Json j = Json::object();
  j["chunks"] = (unsigned long long)n_chunks;
  j["frames"] = (unsigned long long)n_frames;
  Json seq = Json::array();
  for (size_t k = 0; k < sequential.size(); ++k) {
    Json s = Json::object();
    s["chunk"] = (unsigned long long)(k + 1);
    s["points"] = (unsigned long long)sequential[k].n_points;
    s["iterations"] = sequential[k].iterations;
    s["rel_rmse"] = sequential[k].rel_rmse;
    s["inlier_fraction"] = sequential[k].inlier_fraction;
    s["sim3"] = sim3_json(sequential[k].S);
    seq.push_back(s);
  }
  j["sequential_alignments"] = seq;
  Json lp = Json::array();
  size_t accepted = 0;
  for (const auto& l : loops) {
    Json o = Json::object();
    o["later"] = (long long)l.cand.later;
    o["earlier"] = (long long)l.cand.earlier;
    o["similarity"] = l.cand.similarity;
    o["chunk_a"] = l.chunk_a;
    o["chunk_b"] = l.chunk_b;
    o["injected"] = l.injected;
    o["verdict"] = l.verdict;
    if (l.cross >= -1) o["cross_consistency"] = l.cross;
    o["correction_rel"] = l.correction_rel;
    lp.push_back(o);
    accepted += l.verdict == "accepted";
  }
  j["loops"] = lp;
  Json bad = Json::array();
  for (const auto& c : bad_chunks) {
    Json o = Json::object();
    o["chunk"] = (long long)c.id;
    o["reason"] = c.reason;
    bad.push_back(o);
  }
  j["bad_chunks"] = bad;
  j["loops_accepted"] = (unsigned long long)accepted;
  Json g = Json::object();
  g["rounds"] = graph.rounds;
  g["rejected_in_graph"] = (unsigned long long)graph.rejected.size();
  g["initial_cost"] = graph.initial_cost;
  g["final_cost"] = graph.final_cost;
  g["converged"] = graph.converged;
  g["max_sequential_residual"] = graph.max_sequential_residual;
  Json rr = Json::array();
  for (double v : graph.rejected_residual) rr.push_back(v);
  g["rejected_residuals"] = rr;
  j["pose_graph"] = g;
  Json t = Json::object();
  t["align_s"] = seconds_align;
  t["loops_s"] = seconds_loops;
  t["graph_s"] = seconds_graph;
  j["seconds"] = t;
  return j;
}

}  // namespace ffvo::postopt
