#include "intrinsics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "ffvo/runtime/error.h"

namespace ffvo::exporter {

namespace {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

struct AxisFit {
  double f = 0, c = 0, inliers = 0, rms = 0;
};

// u = f x + c over (x_i, u_i); c stays at c0 unless fit_c. IRLS with Tukey's biweight.
AxisFit fit_axis(const std::vector<double>& x, const std::vector<double>& u, double c0, bool fit_c, double half_extent) {
  AxisFit r;
  r.c = c0;
  // Robust start: the median ratio over pixels far from the centre, where it is well defined.
  std::vector<double> ratio;
  for (size_t i = 0; i < x.size(); ++i)
    if (std::abs(u[i] - c0) > 0.25 * half_extent && std::abs(x[i]) > 1e-6) ratio.push_back((u[i] - c0) / x[i]);
  if (ratio.size() < 20) return r;
  r.f = median_of(ratio);
  std::vector<double> res(x.size());
  for (int it = 0; it < 10; ++it) {
    for (size_t i = 0; i < x.size(); ++i) res[i] = std::abs(u[i] - (r.f * x[i] + r.c));
    double sigma = std::max(1.4826 * median_of(res), 0.05);
    double cut = 4.685 * sigma;
    double sww = 0, swx = 0, swxx = 0, swu = 0, swxu = 0, n_in = 0, sse = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      if (res[i] >= cut) continue;
      double a = res[i] / cut, w = (1 - a * a) * (1 - a * a);
      sww += w;
      swx += w * x[i];
      swxx += w * x[i] * x[i];
      swu += w * u[i];
      swxu += w * x[i] * u[i];
      n_in += 1;
      sse += res[i] * res[i];
    }
    if (sww <= 0 || swxx <= 0) return AxisFit();
    if (fit_c) {
      double det = swxx * sww - swx * swx;
      if (std::abs(det) < 1e-12 * swxx * sww) return AxisFit();
      r.f = (swxu * sww - swx * swu) / det;
      r.c = (swxx * swu - swx * swxu) / det;
    } else {
      r.f = (swxu - r.c * swx) / swxx;
    }
    r.inliers = n_in / double(x.size());
    r.rms = std::sqrt(sse / std::max(n_in, 1.0));
  }
  return r;
}

}  // namespace

FocalEstimate estimate_focal(const PointMapsView& m, const FocalOptions& opt) {
  FocalEstimate e;
  e.k.width = m.width;
  e.k.height = m.height;
  e.k.cx = 0.5 * (m.width - 1);
  e.k.cy = 0.5 * (m.height - 1);
  const size_t pixels = size_t(m.width) * size_t(m.height);
  const size_t total = pixels * m.frames;
  // At most ~400k samples a chunk: a regular stride over the pixels (odd, so it walks columns).
  size_t step = std::max<size_t>(1, total / 400000);
  if (step > 1 && step % 2 == 0) ++step;
  double logit_thr = std::log(opt.conf_threshold / (1 - opt.conf_threshold));
  {
    std::vector<double> l;
    for (size_t i = 0; i < total; i += step)
      if (std::isfinite(m.conf_logits[i])) l.push_back(m.conf_logits[i]);
    if (!l.empty()) {
      auto q = l.begin() + std::ptrdiff_t(double(l.size() - 1) * (1 - opt.conf_quantile));
      std::nth_element(l.begin(), q, l.end());
      logit_thr = std::max(logit_thr, *q);
    }
  }
  std::vector<double> xs, us, ys, vs;
  for (size_t i = 0; i < total; i += step) {
    if (!(m.conf_logits[i] > logit_thr)) continue;
    const float* p = m.points + 3 * i;
    if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) && p[2] > 0)) continue;
    size_t pix = i % pixels;
    xs.push_back(double(p[0]) / p[2]);
    ys.push_back(double(p[1]) / p[2]);
    us.push_back(double(pix % size_t(m.width)));
    vs.push_back(double(pix / size_t(m.width)));
  }
  e.points = xs.size();
  if (e.points < opt.min_points) return e;
  AxisFit fx = fit_axis(xs, us, e.k.cx, opt.principal_point, 0.5 * m.width);
  AxisFit fy = fit_axis(ys, vs, e.k.cy, opt.principal_point, 0.5 * m.height);
  if (!(fx.f > 0 && fy.f > 0 && std::isfinite(fx.f) && std::isfinite(fy.f))) return e;
  e.k.fx = fx.f;
  e.k.fy = fy.f;
  e.k.cx = fx.c;
  e.k.cy = fy.c;
  e.inlier_fraction = std::min(fx.inliers, fy.inliers);
  e.rms_px = std::sqrt(0.5 * (fx.rms * fx.rms + fy.rms * fy.rms));
  e.ok = e.inlier_fraction > 0.3 && e.k.cx > 0 && e.k.cx < m.width && e.k.cy > 0 && e.k.cy < m.height;
  return e;
}

Intrinsics combine_focal(const std::vector<FocalEstimate>& chunks) {
  std::vector<double> fx, fy, cx, cy;
  Intrinsics k;
  for (const auto& c : chunks) {
    if (!c.ok) continue;
    fx.push_back(c.k.fx);
    fy.push_back(c.k.fy);
    cx.push_back(c.k.cx);
    cy.push_back(c.k.cy);
    k.width = c.k.width;
    k.height = c.k.height;
  }
  if (fx.empty()) throw Error("intrinsics: no chunk has enough confident points to estimate the focal length");
  k.fx = median_of(fx);
  k.fy = median_of(fy);
  k.cx = median_of(cx);
  k.cy = median_of(cy);
  return k;
}

Intrinsics rescale(const Intrinsics& k, int to_w, int to_h) {
  const double sx = double(to_w) / k.width, sy = double(to_h) / k.height;
  Intrinsics o;
  o.width = to_w;
  o.height = to_h;
  o.fx = k.fx * sx;
  o.fy = k.fy * sy;
  // Scale about the pixel edge (0), not the first pixel's centre: +0.5, scale, -0.5.
  o.cx = (k.cx + 0.5) * sx - 0.5;
  o.cy = (k.cy + 0.5) * sy - 0.5;
  return o;
}

void check_intrinsics(const Intrinsics& k, const std::string& what) {
  auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return std::string(b);
  };
  if (!(std::isfinite(k.fx) && std::isfinite(k.fy) && std::isfinite(k.cx) && std::isfinite(k.cy)))
    throw Error(what + ": intrinsics are not finite");
  if (!(k.fx > 0 && k.fy > 0)) throw Error(what + ": focal lengths must be positive (fx " + num(k.fx) + ", fy " + num(k.fy) + ")");
  if (!(k.fx / k.fy >= 0.5 && k.fx / k.fy <= 2))
    throw Error(what + ": fx / fy = " + num(k.fx / k.fy) + " is outside [0.5, 2]: not a camera of these frames");
  if (!(k.cx >= 0 && k.cx < k.width && k.cy >= 0 && k.cy < k.height))
    throw Error(what + ": principal point (" + num(k.cx) + ", " + num(k.cy) + ") is outside the " +
                std::to_string(k.width) + "x" + std::to_string(k.height) + " input frames");
}

namespace {

// P2 (the left colour camera) or else P0 of a KITTI calib.txt: fx = P[0], cx = P[2], fy = P[5], cy = P[6].
Intrinsics read_kitti_calib(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw file_error(path, "cannot open the calibration file");
  std::string line, p0, p2;
  int lineno = 0;
  while (std::getline(f, line)) {
    ++lineno;
    if (line.rfind("P0:", 0) == 0) p0 = line.substr(3);
    if (line.rfind("P2:", 0) == 0) p2 = line.substr(3);
  }
  const std::string& use = p2.empty() ? p0 : p2;
  if (use.empty()) throw file_error(path, "no P2: or P0: line (not a KITTI calib.txt)");
  std::istringstream in(use);
  double P[12];
  for (int i = 0; i < 12; ++i)
    if (!(in >> P[i])) throw file_error(path, std::string(p2.empty() ? "P0" : "P2") + ": needs 12 numbers");
  Intrinsics k;
  k.fx = P[0];
  k.cx = P[2];
  k.fy = P[5];
  k.cy = P[6];
  if (P[1] != 0 || P[4] != 0) throw file_error(path, "the projection matrix has skew; only pinhole cameras are supported");
  return k;
}

}  // namespace

Intrinsics parse_intrinsics(const std::string& arg, int width, int height) {
  Intrinsics k;
  std::string what;
  if (arg.find(',') != std::string::npos) {
    what = "--intrinsics '" + arg + "'";
    double v[4];
    std::string rest = arg;
    for (int i = 0; i < 4; ++i) {
      size_t comma = rest.find(',');
      std::string tok = rest.substr(0, comma);
      char* end = nullptr;
      v[i] = std::strtod(tok.c_str(), &end);
      if (tok.empty() || *end != '\0') throw Error(what + ": '" + tok + "' is not a number (need fx,fy,cx,cy)");
      if ((comma == std::string::npos) != (i == 3)) throw Error(what + ": need exactly four numbers fx,fy,cx,cy");
      rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
    }
    k.fx = v[0];
    k.fy = v[1];
    k.cx = v[2];
    k.cy = v[3];
  } else {
    what = arg;
    k = read_kitti_calib(arg);
  }
  k.width = width;
  k.height = height;
  check_intrinsics(k, what);
  return k;
}

Json intrinsics_json(const Intrinsics& k) {
  Json j = Json::object();
  j["fx"] = k.fx;
  j["fy"] = k.fy;
  j["cx"] = k.cx;
  j["cy"] = k.cy;
  j["width"] = k.width;
  j["height"] = k.height;
  return j;
}

Intrinsics intrinsics_from_json(const Json& j, const std::string& what) {
  Intrinsics k;
  try {
    k.fx = j.get_number("fx");
    k.fy = j.get_number("fy");
    k.cx = j.get_number("cx");
    k.cy = j.get_number("cy");
    k.width = int(j.get_int("width"));
    k.height = int(j.get_int("height"));
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
  check_intrinsics(k, what);
  return k;
}

}  // namespace ffvo::exporter
