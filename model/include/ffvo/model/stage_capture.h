// Collects the stages a Model::run reports through its StageHook into flat arrays laid out as
// the PyTorch reference stores them (per-frame stages at frame * rows * cols), for comparing a
// run with a reference dump: `ffvo compare` and the golden tests.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "ffvo/model/model.h"

namespace ffvo::model {

struct StageCapture {
  std::map<std::string, std::vector<float>> data;
  StageHook hook() {
    return [this](const std::string& name, int frame, const float* d, int64_t rows, int64_t cols,
                  int64_t ld) {
      auto& v = data[name];
      size_t per = size_t(rows * cols), off = frame >= 0 ? size_t(frame) * per : 0;
      if (v.size() < off + per) v.resize(off + per);
      for (int64_t r = 0; r < rows; ++r)
        for (int64_t c = 0; c < cols; ++c) v[off + size_t(r * cols + c)] = d[r * ld + c];
    };
  }
};

}  // namespace ffvo::model
