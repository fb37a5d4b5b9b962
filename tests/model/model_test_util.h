// Shared helpers of the model tests: golden files, converted blobs, stage capture.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <map>
#include <string>
#include <vector>

#include "ffvo/model/convert.h"
#include "ffvo/model/model.h"
#include "ffvo/model/stage_capture.h"
#include "ffvo/quant/safetensors.h"
#include "ffvo/quant/sensitivity.h"

namespace ffvo::model::testing_util {

inline std::string golden(const std::string& f) {
  return std::string(FFVO_TEST_DATA) + "/golden/" + f;
}

// Every temporary file a test names is removed when the test process exits.
struct TempFiles {
  std::vector<std::string> paths;
  ~TempFiles() {
    for (const auto& p : paths) ::unlink(p.c_str());
  }
};
inline std::string temp_path(const std::string& name) {
  static TempFiles files;
  std::string p = ::testing::TempDir() + "ffvo_model_test_" + std::to_string(::getpid()) + "_" + name;
  files.paths.push_back(p);
  return p;
}

// Converts the tiny golden checkpoint once per process and precision/packing.
inline std::string tiny_blob(Precision p, bool packed = false) {
  static std::map<std::pair<int, bool>, std::string> made;
  auto key = std::make_pair(int(p), packed);
  auto it = made.find(key);
  if (it != made.end()) return it->second;
  std::string out = temp_path(std::string(precision_name(p)) + (packed ? "_packed" : "") + ".ffvo");
  ConvertOptions o;
  o.precision = p;
  o.packed = packed;
  convert_checkpoint(golden("tiny_ffvo.safetensors"), "", out, o);
  made[key] = out;
  return out;
}

using model::StageCapture;  // ffvo/model/stage_capture.h

// max |a - b| / max |b|
inline double max_rel_error(const std::vector<float>& test, const std::vector<float>& ref) {
  if (test.size() != ref.size() || ref.empty()) return 1e30;
  return quant::compare(ref.data(), test.data(), ref.size()).max_rel;
}

inline std::vector<float> frames_chw(int* t, int* h, int* w) {
  quant::SafetensorsFile f(golden("tiny_frames.safetensors"));
  const auto& imgs = f.get("imgs");
  *t = int(imgs.shape[1]);
  *h = int(imgs.shape[3]);
  *w = int(imgs.shape[4]);
  return f.read_f32("imgs");
}

}  // namespace ffvo::model::testing_util
