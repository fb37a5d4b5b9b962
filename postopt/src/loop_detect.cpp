// Blocked cosine-similarity search (Eigen GEMM per block of queries) with per-query top-k.
#include "ffvo/postopt/loop_detect.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>

#include "ffvo/runtime/error.h"

namespace ffvo::postopt {

std::vector<LoopCandidate> detect_loops(const std::vector<float>& features, int dim,
                                        const std::vector<int64_t>& frames, const LoopDetectOptions& opt) {
  const size_t n = frames.size();
  if (dim <= 0 || features.size() != n * size_t(dim))
    throw Error("loop detection: " + std::to_string(features.size()) + " feature values for " +
                std::to_string(n) + " frames of dimension " + std::to_string(dim));
  for (size_t i = 1; i < n; ++i)
    if (frames[i] <= frames[i - 1]) throw Error("loop detection: frame indices must increase");
  using Mat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Mat F = Eigen::Map<const Mat>(features.data(), long(n), dim);
  if (!F.allFinite()) throw Error("loop detection: a feature value is not finite");
  if (opt.standardize && n > 1) {
    Eigen::RowVectorXd mean = F.cast<double>().colwise().mean();
    Eigen::RowVectorXd sd = ((F.cast<double>().rowwise() - mean).array().square().colwise().sum() / double(n)).sqrt();
    for (long c = 0; c < dim; ++c) {
      const double inv = sd(c) > 1e-12 ? 1.0 / sd(c) : 0.0;  // a constant dimension says nothing
      F.col(c) = ((F.col(c).cast<double>().array() - mean(c)) * inv).cast<float>();
    }
  }
  for (long i = 0; i < long(n); ++i) {
    float nr = F.row(i).norm();
    if (!std::isfinite(nr)) throw Error("loop detection: feature of frame " + std::to_string(frames[size_t(i)]) + " is not finite");
    if (nr > 0) F.row(i) /= nr;
  }
  std::vector<LoopCandidate> cand;
  const long block = 256;
  for (long q0 = 0; q0 < long(n); q0 += block) {
    long q1 = std::min(long(n), q0 + block);
    // Only earlier frames at least min_gap away can match: columns [0, last allowed).
    long cols = 0;
    while (cols < long(n) && frames[size_t(cols)] <= frames[size_t(q1 - 1)] - opt.min_gap) ++cols;
    if (cols == 0) continue;
    Mat S = F.middleRows(q0, q1 - q0) * F.topRows(cols).transpose();
    for (long q = q0; q < q1; ++q) {
      std::vector<std::pair<float, long>> best;
      for (long c = 0; c < cols; ++c) {
        if (frames[size_t(c)] > frames[size_t(q)] - opt.min_gap) break;
        float s = S(q - q0, c);
        if (s < opt.min_similarity) continue;
        best.emplace_back(s, c);
      }
      size_t k = std::min(best.size(), size_t(std::max(1, opt.top_k)));
      std::partial_sort(best.begin(), best.begin() + long(k), best.end(),
                        [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
      for (size_t t = 0; t < k; ++t) cand.push_back({frames[size_t(q)], frames[size_t(best[t].second)], best[t].first});
    }
  }
  std::sort(cand.begin(), cand.end(), [](const LoopCandidate& a, const LoopCandidate& b) {
    if (a.similarity != b.similarity) return a.similarity > b.similarity;
    return a.later != b.later ? a.later < b.later : a.earlier < b.earlier;
  });
  std::vector<LoopCandidate> kept;
  for (const auto& c : cand) {
    bool suppressed = false;
    for (const auto& k : kept)
      if (std::llabs(c.later - k.later) <= opt.nms_radius && std::llabs(c.earlier - k.earlier) <= opt.nms_radius) {
        suppressed = true;
        break;
      }
    if (suppressed) continue;
    kept.push_back(c);
    if (int(kept.size()) >= opt.max_loops) break;
  }
  return kept;
}

}  // namespace ffvo::postopt
