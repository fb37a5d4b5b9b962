// The per-layer sensitivity report covers every GEMM layer with sane statistics.
#include <unistd.h>

#include <cstdio>
#include <set>

#include "model_test_util.h"
#include "ffvo/model/sensitivity.h"

namespace ffvo::model {
namespace {

using namespace testing_util;

TEST(Sensitivity, EveryGemmLayerGetsARow) {
  Model net(tiny_blob(Precision::F32));
  int t, h, w;
  std::vector<float> imgs = frames_chw(&t, &h, &w);
  SensitivityInput in{imgs, t, h, w};
  ConvertOptions o;
  o.precision = Precision::Int8;
  quant::SensitivityReport rep = layer_sensitivity(net, in, Precision::Int8, o);
  std::set<std::string> names;
  size_t s8 = 0;
  for (const auto& r : rep.rows()) {
    names.insert(r.name);
    EXPECT_GT(r.stats.n, 0) << r.name;
    EXPECT_LE(r.stats.cosine, 1.0 + 1e-9) << r.name;
    EXPECT_EQ(r.stats.n_nonfinite, 0) << r.name;
    if (r.format == "s8") {
      ++s8;
      EXPECT_GT(r.stats.cosine, 0.99) << r.name;
      EXPECT_GT(r.stats.max_abs, 0.0) << r.name << ": an s8 layer cannot be exact";
    }
    if (r.format == "f32") {
      EXPECT_EQ(r.stats.max_abs, 0.0) << r.name;
    }
  }
  EXPECT_EQ(names.size(), rep.rows().size());
  EXPECT_TRUE(names.count("encoder.patch_embed.proj"));
  EXPECT_TRUE(names.count("pose_decoder.stages.2.temporal.attn.kv"));
  EXPECT_GT(s8, 50u);
  auto worst = rep.worst_first();
  std::printf("most sensitive:");
  for (size_t i = 0; i < 8 && i < worst.size(); ++i)
    std::printf(" %s %s %.6f;", rep.rows()[worst[i]].name.c_str(),
                rep.rows()[worst[i]].format.c_str(), rep.rows()[worst[i]].stats.cosine);
  std::printf("\n");
}

}  // namespace
}  // namespace ffvo::model
