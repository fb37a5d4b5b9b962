// Config parsing and the tensor schema (names + shapes exactly as spec/pi3_state_dict.tsv).
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "ffvo/model/config.h"
#include "ffvo/model/schema.h"
#include "ffvo/runtime/error.h"
#include "../common/shared_data.h"

namespace ffvo::model {
namespace {

TEST(Schema, FullConfigMatchesThePi3StateDictList) {
  FFVO_REQUIRE_SHARED("spec/pi3_state_dict.tsv");
  std::ifstream in(std::string(FFVO_SHARED_DIR) + "/spec/pi3_state_dict.tsv");
  ASSERT_TRUE(in) << "spec/pi3_state_dict.tsv not found";
  std::map<std::string, std::string> want;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string name, shape;
    std::getline(ss, name, '\t');
    std::getline(ss, shape, '\t');
    // "(1, 3, 1, 1)" -> "[1, 3, 1, 1]"; "(1024,)" -> "[1024]"
    std::string s = shape.substr(1, shape.size() - 2);
    if (!s.empty() && s.back() == ',') s.pop_back();
    want[name] = "[" + s + "]";
  }
  ASSERT_EQ(want.size(), 1210u);
  auto schema = pi3_schema(full_pi3_config(), true);
  EXPECT_EQ(schema.size(), want.size());
  int64_t params = 0;
  for (const auto& e : schema) {
    auto it = want.find(e.name);
    ASSERT_NE(it, want.end()) << "schema has " << e.name << ", the state dict does not";
    EXPECT_EQ(shape_string(e.shape), it->second) << e.name;
    int64_t n = 1;
    for (auto d : e.shape) n *= d;
    params += n;
  }
  EXPECT_EQ(params, 958696738);  // parameters + 6 buffer elements (spec/pi3.md 8.2)
}

TEST(Schema, PoseDecoderHasItsNamedLayers) {
  auto s = pose_decoder_schema(full_pose_decoder_config());
  std::map<std::string, std::string> by;
  int64_t params = 0, aux = 0;
  for (const auto& e : s) {
    by[e.name] = shape_string(e.shape);
    int64_t n = 1;
    for (auto d : e.shape) n *= d;
    (e.optional ? aux : params) += n;
  }
  EXPECT_EQ(by["pose_decoder.cam_embed"], "[14, 1024]");
  EXPECT_EQ(by["pose_decoder.stages.2.temporal.attn.kv.weight"], "[2048, 1024]");
  EXPECT_EQ(by["pose_decoder.head.fc_rot.weight"], "[6, 512]");
  EXPECT_EQ(by["pose_decoder.aux_head.weight"], "[369, 1024]");
  EXPECT_EQ(params + aux, 105915770);  // docs/reference.md 3
}

TEST(Config, RoundTripsAndRefusesBadValues) {
  ModelConfig c;
  c.has_pose_decoder = true;
  c.pd.window = 3;
  ModelConfig back = parse_model_config(model_config_json(c), "test");
  EXPECT_TRUE(back.has_pose_decoder);
  EXPECT_EQ(back.pd.window, 3);
  EXPECT_EQ(back.pi3.enc_depth, 24);
  EXPECT_FLOAT_EQ(back.pi3.ln_eps, 1e-6f);

  Json bad = model_config_json(c);
  bad["enc_heads"] = 5;  // 1024 / 5 is not an integer
  EXPECT_THROW(parse_model_config(bad, "test"), Error);
  Json unknown = Json::object();
  unknown["enc_width"] = 3;
  try {
    parse_model_config(unknown, "cfg.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("enc_width"), std::string::npos) << e.what();
  }
  Json odd = Json::object();
  odd["dec_depth"] = 3;
  EXPECT_THROW(parse_model_config(odd, "test"), Error);
}

// Values the struct's int / float cannot hold are errors naming the key, not narrowed into a
// different network (fuzz/fuzz_manifest: enc_dim 4294967424 was read as 128).
TEST(Config, RefusesValuesOutOfTheStructsRange) {
  ModelConfig c;
  for (const char* key : {"enc_dim", "pos_grid"}) {
    Json j = model_config_json(c);
    j[key] = (long long)(4294967296LL + 1024);
    try {
      parse_model_config(j, "cfg.json");
      FAIL() << key;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
  Json eps = model_config_json(c);
  eps["ln_eps"] = 1e300;  // finite as a double, infinite as the float the model uses
  EXPECT_THROW(parse_model_config(eps, "cfg.json"), Error);
}

}  // namespace
}  // namespace ffvo::model
