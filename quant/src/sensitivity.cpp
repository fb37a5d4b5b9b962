// Error statistics (double accumulation) and the per-layer sensitivity table.
#include "ffvo/quant/sensitivity.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "ffvo/runtime/error.h"

namespace ffvo::quant {

ErrorStats compare(const float* ref, const float* test, size_t n) {
  if (n == 0) throw Error("compare: no elements (empty or mismatched arrays)");
  ErrorStats s;
  s.n = int64_t(n);
  double dot = 0, nr = 0, nt = 0, sq = 0;
  for (size_t i = 0; i < n; ++i) {
    double r = ref[i], t = test[i];
    if (!std::isfinite(t)) {
      if (std::isfinite(r)) ++s.n_nonfinite;
      continue;
    }
    if (!std::isfinite(r)) continue;  // the reference itself overflowed: nothing to measure
    double d = std::fabs(r - t);
    dot += r * t;
    nr += r * r;
    nt += t * t;
    sq += d * d;
    s.max_abs = std::max(s.max_abs, d);
    s.ref_max_abs = std::max(s.ref_max_abs, std::fabs(r));
  }
  if (nr == 0 && nt == 0) {
    s.cosine = 1.0;
  } else if (nr == 0 || nt == 0) {
    s.cosine = 0.0;
  } else {
    s.cosine = dot / (std::sqrt(nr) * std::sqrt(nt));
  }
  if (s.n_nonfinite) s.cosine = 0.0;  // a NaN in the test path is a failure whatever the rest says
  s.rmse = std::sqrt(sq / double(n));
  s.max_rel = s.ref_max_abs > 0 ? s.max_abs / s.ref_max_abs : (s.max_abs > 0 ? INFINITY : 0.0);
  return s;
}

void SensitivityReport::add(const std::string& name, const std::string& format,
                            const ErrorStats& stats) {
  rows_.push_back({name, format, stats});
}

namespace {
std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
}  // namespace

std::string SensitivityReport::table(double flag_below) const {
  const char* head[] = {"layer", "format", "cosine", "max abs", "max rel", "rmse", "n"};
  std::vector<std::vector<std::string>> cells;
  for (const auto& r : rows_) {
    std::string cos = fmt("%.6f", r.stats.cosine);
    if (r.stats.cosine < flag_below) cos += " <-";
    if (r.stats.n_nonfinite) cos += " (" + std::to_string(r.stats.n_nonfinite) + " non-finite)";
    cells.push_back({r.name, r.format, cos, fmt("%.3e", r.stats.max_abs),
                     fmt("%.3e", r.stats.max_rel), fmt("%.3e", r.stats.rmse),
                     std::to_string(r.stats.n)});
  }
  size_t w[7];
  for (int c = 0; c < 7; ++c) {
    w[c] = std::string(head[c]).size();
    for (const auto& row : cells) w[c] = std::max(w[c], row[c].size());
  }
  auto line = [&](const std::vector<std::string>& v) {
    std::string s = "|";
    for (int c = 0; c < 7; ++c) {
      bool right = c >= 2;  // numbers right-aligned
      std::string pad(w[c] - v[c].size(), ' ');
      s += " " + (right ? pad + v[c] : v[c] + pad) + " |";
    }
    return s + "\n";
  };
  std::string out = line({head, head + 7});
  out += "|";
  for (int c = 0; c < 7; ++c) out += std::string(w[c] + 1, '-') + (c >= 2 ? ":|" : "-|");
  out += "\n";
  for (const auto& row : cells) out += line(row);
  return out;
}

std::string SensitivityReport::tsv() const {
  std::string out = "layer\tformat\tcosine\tmax_abs\tmax_rel\trmse\tn\tn_nonfinite\n";
  for (const auto& r : rows_) {
    out += r.name + "\t" + r.format + "\t" + fmt("%.9g", r.stats.cosine) + "\t" +
           fmt("%.9g", r.stats.max_abs) + "\t" + fmt("%.9g", r.stats.max_rel) + "\t" +
           fmt("%.9g", r.stats.rmse) + "\t" + std::to_string(r.stats.n) + "\t" +
           std::to_string(r.stats.n_nonfinite) + "\n";
  }
  return out;
}

Json error_stats_json(const ErrorStats& e) {
  Json o = Json::object();
  o["cosine"] = e.cosine;
  o["max_abs"] = e.max_abs;
  o["max_rel"] = std::isfinite(e.max_rel) ? Json(e.max_rel) : Json();
  o["rmse"] = e.rmse;
  o["n"] = e.n;
  o["n_nonfinite"] = e.n_nonfinite;
  return o;
}

Json SensitivityReport::to_json() const {
  Json arr = Json::array();
  for (const auto& r : rows_) {
    Json o = error_stats_json(r.stats);
    o["name"] = r.name;
    o["format"] = r.format;
    arr.push_back(std::move(o));
  }
  return arr;
}

std::vector<size_t> SensitivityReport::worst_first() const {
  std::vector<size_t> idx(rows_.size());
  std::iota(idx.begin(), idx.end(), size_t(0));
  std::stable_sort(idx.begin(), idx.end(), [&](size_t a, size_t b) {
    return rows_[a].stats.cosine < rows_[b].stats.cosine;
  });
  return idx;
}

}  // namespace ffvo::quant
