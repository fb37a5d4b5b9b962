#include "ffvo/map/cloud.h"

#include <cmath>
#include <cstdio>

#include "ffvo/runtime/error.h"

namespace ffvo::map {

void Cloud::reserve(size_t n) {
  positions.reserve(n);
  colors.reserve(n);
  confidence.reserve(n);
  frame.reserve(n);
}

void Cloud::clear() {
  positions.clear();
  colors.clear();
  confidence.clear();
  frame.clear();
}

void check_cloud(const Cloud& c, const std::string& what) {
  const size_t n = c.size();
  if (n == 0) throw Error(what + ": the cloud has no points");
  auto check_len = [&](size_t len, const char* name) {
    if (len != 0 && len != n)
      throw Error(what + ": " + std::to_string(len) + " " + name + " for " + std::to_string(n) +
                  " points");
  };
  check_len(c.colors.size(), "colours");
  check_len(c.confidence.size(), "confidences");
  check_len(c.frame.size(), "frame indices");
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = c.positions[i];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
      char buf[160];
      std::snprintf(buf, sizeof buf, ": point %zu is not finite (%g, %g, %g)", i, p.x(), p.y(),
                    p.z());
      throw Error(what + buf);
    }
  }
  for (size_t i = 0; i < c.confidence.size(); ++i)
    if (!std::isfinite(c.confidence[i]))
      throw Error(what + ": confidence of point " + std::to_string(i) + " is not finite");
}

}  // namespace ffvo::map
