// Umeyama on a known Sim(3) (weighted, and the true LS scale vs VGGT-Long's RMS ratio), Huber
// IRLS with gross outliers, and chunk alignment from shared frames in two random gauges, on point
// maps and on camera poses.
#include <gtest/gtest.h>

#include <random>

#include "ffvo/postopt/camera_align.h"
#include "ffvo/postopt/chunk_align.h"
#include "ffvo/postopt/umeyama.h"
#include "ffvo/runtime/error.h"

using namespace ffvo::postopt;

namespace {

Sim3 random_sim3(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Sim3 S;
  S.s = std::exp(g(rng));
  S.R = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
  S.t = Eigen::Vector3d(g(rng), g(rng), g(rng)) * 10;
  return S;
}

void expect_sim3_near(const Sim3& a, const Sim3& b, double tol) {
  EXPECT_NEAR(a.s, b.s, tol * b.s);
  EXPECT_LT(rotation_angle(a.R * b.R.transpose()), tol);
  EXPECT_LT((a.t - b.t).norm(), tol * (1 + b.t.norm()));
}

// Ten frames from `first` of a camera moving along z at `speed` (0: standing), seen in the gauge
// G (world -> chunk), with one fixed world point per (frame, pixel).
ChunkData make_chunk(int64_t id, int64_t first, const Sim3& G, double speed = 1.0) {
  ChunkData c;
  c.id = id;
  c.height = 6;
  c.width = 8;
  c.feature_dim = 2;
  std::mt19937_64 r2(uint64_t(id) + 100);
  std::normal_distribution<double> n2;
  for (int64_t f = first; f < first + 10; ++f) {
    c.frames.push_back(f);
    Eigen::Isometry3d w = Eigen::Isometry3d::Identity();  // true camera f: moves along z
    w.linear() = Eigen::AngleAxisd(0.02 * double(f), Eigen::Vector3d::UnitY()).toRotationMatrix();
    w.translation() = Eigen::Vector3d(0.1 * double(f), 0, double(f)) * speed;
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = G.R * w.linear();
    p.translation() = G * w.translation();
    c.poses.push_back(p);
    for (int px = 0; px < 48; ++px) {
      // A fixed world point per (frame, pixel), seen identically by both chunks up to noise.
      Eigen::Vector3d local(double(px % 8) - 3.5, double(px / 8) - 2.5, 8 + double((px * 7 + f) % 5));
      Eigen::Vector3d l = local * G.s * (1 + 0.002 * n2(r2));
      for (int k = 0; k < 3; ++k) c.points.push_back(float(l[k]));
      c.conf_logits.push_back(2.f);
    }
    c.features.insert(c.features.end(), {1.f, 0.f});
  }
  return c;
}

}  // namespace

TEST(Umeyama, RecoversKnownSim3ExactlyAndWithWeights) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 5; ++trial) {
    Sim3 S = random_sim3(rng);
    std::vector<Eigen::Vector3d> p, q;
    std::vector<double> w;
    for (int i = 0; i < 50; ++i) {
      p.emplace_back(g(rng), g(rng), g(rng));
      q.push_back(S * p.back());
      w.push_back(0.1 + std::abs(g(rng)));
    }
    expect_sim3_near(umeyama(p, q, {}, true), S, 1e-9);
    expect_sim3_near(umeyama(p, q, w, true), S, 1e-9);
    Sim3 rigid = umeyama(p, q, {}, false);
    EXPECT_EQ(rigid.s, 1.0);
    EXPECT_LT(rotation_angle(rigid.R * S.R.transpose()), 1e-9);  // rotation unaffected by scale
  }
}

TEST(Umeyama, LeastSquaresScaleIsUnbiasedUnlikeRmsRatio) {
  // Noise on the target inflates the ratio of RMS radii (VGGT-Long) but not Umeyama's scale.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g;
  std::vector<Eigen::Vector3d> p, q;
  for (int i = 0; i < 20000; ++i) {
    p.emplace_back(g(rng), g(rng), g(rng));
    q.push_back(2.0 * p.back() + 0.5 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
  }
  Sim3 S = umeyama(p, q, {}, true);
  EXPECT_NEAR(S.s, 2.0, 0.01);
  double rp = 0, rq = 0;
  for (size_t i = 0; i < p.size(); ++i) { rp += p[i].squaredNorm(); rq += q[i].squaredNorm(); }
  EXPECT_GT(std::sqrt(rq / rp), 2.02);  // the RMS-ratio estimate is biased upward
}

TEST(Umeyama, RejectsDegenerateInput) {
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(i, 0, 0);
  EXPECT_THROW(umeyama(line, line, {}, true), ffvo::Error);
  EXPECT_THROW(umeyama(line, std::vector<Eigen::Vector3d>(9), {}, true), ffvo::Error);
  std::vector<Eigen::Vector3d> pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  EXPECT_THROW(umeyama(pts, pts, {0, 0, 0, 0}, true), ffvo::Error);
}

TEST(RobustSim3, HuberIrlsIgnoresGrossOutliers) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> U(0, 1);
  Sim3 S = random_sim3(rng);
  Correspondences c;
  for (int i = 0; i < 4000; ++i) {
    Eigen::Vector3d p(g(rng) * 5, g(rng) * 2, 5 + 20 * U(rng));
    Eigen::Vector3d q = S * p;
    double depth = (q - S.t).norm() + 1;
    q += 0.005 * depth * Eigen::Vector3d(g(rng), g(rng), g(rng));
    if (U(rng) < 0.25) q += depth * Eigen::Vector3d(g(rng), g(rng), g(rng));  // 25 % gross outliers
    c.src.push_back(p);
    c.dst.push_back(q);
    c.w0.push_back(1.0);
    c.depth.push_back(depth);
  }
  AlignOptions opt;
  AlignResult r = robust_sim3(c, opt, "test");
  expect_sim3_near(r.S, S, 5e-3);
  EXPECT_NEAR(r.inlier_fraction, 0.75, 0.05);
  // Plain weighted Umeyama on the same data is far off: the IRLS is what makes it work.
  Sim3 plain = umeyama(c.src, c.dst, {}, true);
  EXPECT_GT(std::abs(plain.s / S.s - 1) + rotation_angle(plain.R * S.R.transpose()), 0.02);
}

TEST(ChunkAlign, SharedFramesInTwoRandomGauges) {
  std::mt19937_64 rng(11);
  const Sim3 G1 = random_sim3(rng), G2 = random_sim3(rng);  // world -> chunk gauges
  ChunkData a = make_chunk(0, 0, G1), b = make_chunk(1, 5, G2);  // frames 5..9 shared
  AlignResult r = align_chunks(a, b, AlignOptions());
  Sim3 truth = G1 * G2.inverse();  // chunk-b coords -> world -> chunk-a coords
  expect_sim3_near(r.S, truth, 5e-3);
  EXPECT_EQ(r.n_points, 5u * 48u);
  ChunkData c = make_chunk(2, 20, G2);  // no shared frames
  EXPECT_THROW(align_chunks(a, c, AlignOptions()), ffvo::Error);
}

TEST(CameraAlign, RecoversTheGaugeFromSharedPosesAlone) {
  std::mt19937_64 rng(12);
  const Sim3 G1 = random_sim3(rng), G2 = random_sim3(rng);
  ChunkData a = make_chunk(0, 0, G1), b = make_chunk(1, 5, G2);
  AlignResult r = align_on_cameras(a, b, AlignOptions());
  expect_sim3_near(r.S, G1 * G2.inverse(), 1e-9);  // the poses are exact: so is the answer
  EXPECT_TRUE(r.on_cameras);
  EXPECT_EQ(r.n_points, 5u);
  EXPECT_LT(r.rel_rmse, 1e-9);
  // Pure straight driving (collinear centres) is not degenerate: R comes from the orientations.
  std::mt19937_64 rng2(13);
  const Sim3 G3 = random_sim3(rng2);
  ChunkData c = make_chunk(2, 5, G3, 1.0);
  AlignOptions on_cams;
  on_cams.on = AlignOn::kCameras;
  expect_sim3_near(align_chunks_auto(a, c, on_cams).S, G1 * G3.inverse(), 1e-9);
}

TEST(CameraAlign, StandingCameraFallsBackToPointMaps) {
  std::mt19937_64 rng(14);
  const Sim3 G1 = random_sim3(rng), G2 = random_sim3(rng);
  ChunkData a = make_chunk(0, 0, G1, 0.0), b = make_chunk(1, 5, G2, 0.0);
  EXPECT_THROW(align_on_cameras(a, b, AlignOptions()), ffvo::Error);  // no motion, no scale
  AlignOptions on_cams;
  on_cams.on = AlignOn::kCameras;
  AlignResult r = align_chunks_auto(a, b, on_cams);
  EXPECT_FALSE(r.on_cameras);
  expect_sim3_near(r.S, G1 * G2.inverse(), 5e-3);
  ChunkData lone = make_chunk(2, 30, G2);  // one shared frame at most: refused, naming chunks
  try {
    align_on_cameras(a, lone, AlignOptions());
    FAIL() << "expected ffvo::Error";
  } catch (const ffvo::Error& e) {
    EXPECT_NE(std::string(e.what()).find("chunk 2 to chunk 0"), std::string::npos) << e.what();
  }
}
