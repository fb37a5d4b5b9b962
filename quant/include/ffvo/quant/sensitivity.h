// Error statistics between a reference float array (fp32 path) and a test array (int8 / bf16
// path), and a report table of them per layer: the quantization sensitivity report of
// spec/runtime.md 3.6 (a tool to choose which layers stay in bf16, not a gate).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ffvo/runtime/json.h"

namespace ffvo::quant {

struct ErrorStats {
  int64_t n = 0;
  double cosine = 1.0;     // <ref, test> / (|ref| |test|); 1 when both are all-zero, 0 when one is
  double max_abs = 0.0;    // max_i |ref_i - test_i|
  double max_rel = 0.0;    // max_abs / max_i |ref_i| (0 when ref is all-zero and so is the error)
  double rmse = 0.0;       // sqrt(mean (ref - test)^2)
  double ref_max_abs = 0.0;
  int64_t n_nonfinite = 0; // elements where test is NaN/inf but ref is finite
};

// Accumulates in double. Throws ffvo::Error if n is 0.
ErrorStats compare(const float* ref, const float* test, size_t n);

// {"cosine", "max_abs", "max_rel", "rmse", "n", "n_nonfinite"}; an infinite max_rel (reference
// all-zero, test not) is null, as JSON has no spelling for infinity.
Json error_stats_json(const ErrorStats& e);
inline ErrorStats compare(const std::vector<float>& ref, const std::vector<float>& test);

struct SensitivityRow {
  std::string name;    // "encoder.blocks.3.mlp.fc2"
  std::string format;  // what the test path used for it: "s8", "bf16", ...
  ErrorStats stats;
};

class SensitivityReport {
 public:
  void add(const std::string& name, const std::string& format, const ErrorStats& stats);
  const std::vector<SensitivityRow>& rows() const { return rows_; }

  // Plain-text table with aligned columns (Markdown pipe syntax, so docs can include it):
  // | layer | format | cosine | max abs | max rel | rmse | n |
  // Rows with cosine below `flag_below` get a "<-" mark.
  std::string table(double flag_below = 0.999) const;
  // Tab-separated, one header line; numbers in %.9g.
  std::string tsv() const;
  Json to_json() const;  // [{"name", "format", "cosine", "max_abs", "max_rel", "rmse", "n"}]
  // Indices of rows sorted by ascending cosine (the most sensitive first).
  std::vector<size_t> worst_first() const;

 private:
  std::vector<SensitivityRow> rows_;
};

inline ErrorStats compare(const std::vector<float>& ref, const std::vector<float>& test) {
  if (ref.size() != test.size()) return compare(ref.data(), test.data(), 0);  // throws
  return compare(ref.data(), test.data(), ref.size());
}

}  // namespace ffvo::quant
