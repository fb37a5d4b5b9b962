// Error statistics between reference and test arrays, and the per-layer report table.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "ffvo/quant/sensitivity.h"
#include "ffvo/runtime/error.h"

using namespace ffvo;
using namespace ffvo::quant;

TEST(Sensitivity, IdenticalArrays) {
  std::vector<float> a = {1, -2, 3, 0.5f};
  ErrorStats s = compare(a, a);
  EXPECT_EQ(s.n, 4);
  EXPECT_NEAR(s.cosine, 1.0, 1e-15);
  EXPECT_EQ(s.max_abs, 0.0);
  EXPECT_EQ(s.max_rel, 0.0);
  EXPECT_EQ(s.rmse, 0.0);
  EXPECT_EQ(s.ref_max_abs, 3.0);
}

TEST(Sensitivity, KnownValues) {
  std::vector<float> ref = {3, 0, 0, 4}, test = {3, 0, 0, 3};
  ErrorStats s = compare(ref, test);
  EXPECT_NEAR(s.cosine, (9.0 + 12.0) / (5.0 * std::sqrt(18.0)), 1e-12);
  EXPECT_EQ(s.max_abs, 1.0);
  EXPECT_EQ(s.max_rel, 0.25);
  EXPECT_NEAR(s.rmse, 0.5, 1e-15);
  // Orthogonal and opposite.
  EXPECT_NEAR(compare(std::vector<float>{1, 0}, std::vector<float>{0, 1}).cosine, 0.0, 1e-15);
  EXPECT_NEAR(compare(std::vector<float>{1, 2}, std::vector<float>{-1, -2}).cosine, -1.0, 1e-15);
  // All-zero cases.
  EXPECT_EQ(compare(std::vector<float>{0, 0}, std::vector<float>{0, 0}).cosine, 1.0);
  ErrorStats z = compare(std::vector<float>{0, 0}, std::vector<float>{0, 1});
  EXPECT_EQ(z.cosine, 0.0);
  EXPECT_TRUE(std::isinf(z.max_rel));
}

TEST(Sensitivity, NonFiniteTestValuesAreCountedAndFail) {
  std::vector<float> ref = {1, 2, 3}, test = {1, NAN, 3};
  ErrorStats s = compare(ref, test);
  EXPECT_EQ(s.n_nonfinite, 1);
  EXPECT_EQ(s.cosine, 0.0);
}

TEST(Sensitivity, EmptyOrMismatchedIsAnError) {
  EXPECT_THROW(compare(std::vector<float>{}, std::vector<float>{}), Error);
  EXPECT_THROW(compare(std::vector<float>{1}, std::vector<float>{1, 2}), Error);
}

TEST(Sensitivity, ReportTableTsvJsonAndOrder) {
  SensitivityReport r;
  r.add("encoder.blocks.0.attn.qkv", "s8", compare(std::vector<float>{1, 2, 3}, std::vector<float>{1, 2, 3.01f}));
  r.add("encoder.blocks.0.mlp.fc2", "s8", compare(std::vector<float>{1, 0}, std::vector<float>{0.9f, 0.5f}));
  r.add("point_head.proj", "bf16", compare(std::vector<float>{1, 0}, std::vector<float>{1, 0}));
  std::string t = r.table(0.999);
  // One header, one rule, three rows, all lines the same width.
  std::vector<std::string> lines;
  for (size_t b = 0, e; (e = t.find('\n', b)) != std::string::npos; b = e + 1)
    lines.push_back(t.substr(b, e - b));
  ASSERT_EQ(lines.size(), 5u);
  for (const auto& l : lines) EXPECT_EQ(l.size(), lines[0].size()) << l;
  EXPECT_NE(lines[0].find("| layer"), std::string::npos);
  EXPECT_NE(lines[3].find("encoder.blocks.0.mlp.fc2"), std::string::npos);
  EXPECT_NE(lines[3].find("<-"), std::string::npos);   // flagged: cosine ~0.87
  EXPECT_EQ(lines[2].find("<-"), std::string::npos);   // not flagged
  EXPECT_EQ(lines[4].find("<-"), std::string::npos);
  std::string tsv = r.tsv();
  EXPECT_EQ(tsv.rfind("layer\tformat\tcosine", 0), 0u);
  EXPECT_NE(tsv.find("point_head.proj\tbf16\t1\t0\t0\t0\t2\t0\n"), std::string::npos) << tsv;
  Json j = r.to_json();
  ASSERT_EQ(j.size(), 3u);
  EXPECT_EQ(j[1].get_string("name"), "encoder.blocks.0.mlp.fc2");
  EXPECT_EQ(j[2].get_number("cosine"), 1.0);
  EXPECT_EQ(Json::parse(j.dump()), j);
  std::vector<size_t> worst = r.worst_first();
  EXPECT_EQ(worst[0], 1u);
  EXPECT_EQ(worst[2], 2u);
}
