// Bad checkpoints, bad blobs and bad frames are refused with the tensor's / file's name.
#include <unistd.h>

#include <cstring>
#include <fstream>

#include "model_test_util.h"
#include "ffvo/quant/blob_writer.h"
#include "ffvo/runtime/blob.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"

namespace ffvo::model {
namespace {

using namespace testing_util;

struct StTensor {
  std::string name, dtype;
  std::vector<int64_t> shape;
  std::vector<uint8_t> bytes;
};

// The golden checkpoint's tensors (as stored), for editing.
std::vector<StTensor> golden_tensors(std::string* config) {
  quant::SafetensorsFile f(golden("tiny_ffvo.safetensors"));
  for (const auto& kv : f.metadata())
    if (kv.first == "ffvo_config") *config = kv.second;
  std::vector<StTensor> v;
  for (const auto& t : f.tensors()) {
    StTensor s{t.name, t.dtype_name, t.shape, {}};
    const uint8_t* p = static_cast<const uint8_t*>(t.data);
    s.bytes.assign(p, p + t.size);
    v.push_back(std::move(s));
  }
  return v;
}

std::string write_safetensors(const std::string& name, const std::vector<StTensor>& ts,
                              const std::string& config) {
  Json h = Json::object();
  uint64_t off = 0;
  for (const auto& t : ts) {
    Json e = Json::object();
    e["dtype"] = t.dtype;
    Json shape = Json::array();
    for (auto d : t.shape) shape.push_back(Json((long long)d));
    e["shape"] = shape;
    Json offs = Json::array();
    offs.push_back(Json((unsigned long long)off));
    offs.push_back(Json((unsigned long long)(off + t.bytes.size())));
    e["data_offsets"] = offs;
    h[t.name] = e;
    off += t.bytes.size();
  }
  Json meta = Json::object();
  meta["ffvo_config"] = config;
  h["__metadata__"] = meta;
  std::string hs = h.dump();
  std::string path = temp_path(name + ".safetensors");
  std::ofstream out(path, std::ios::binary);
  uint64_t n = hs.size();
  out.write(reinterpret_cast<const char*>(&n), 8);
  out.write(hs.data(), std::streamsize(hs.size()));
  for (const auto& t : ts) out.write(reinterpret_cast<const char*>(t.bytes.data()), std::streamsize(t.bytes.size()));
  return path;
}

// Converting `ckpt` must fail with a message that names `tensor`.
void expect_convert_refuses(const std::string& ckpt, const std::string& tensor) {
  try {
    convert_checkpoint(ckpt, "", temp_path("refused.ffvo"), ConvertOptions{});
    FAIL() << "converted a bad checkpoint (" << tensor << ")";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(tensor), std::string::npos) << e.what();
  }
  EXPECT_NE(::access(temp_path("refused.ffvo").c_str(), F_OK), 0) << "a refused blob was written";
}

TEST(BadCheckpoint, MissingTensorIsNamed) {
  std::string cfg;
  auto ts = golden_tensors(&cfg);
  const std::string victim = "decoder.2.attn.qkv.weight";
  ts.erase(std::remove_if(ts.begin(), ts.end(), [&](const StTensor& t) { return t.name == victim; }),
           ts.end());
  expect_convert_refuses(write_safetensors("missing", ts, cfg), victim);
}

TEST(BadCheckpoint, ExtraTensorIsNamed) {
  std::string cfg;
  auto ts = golden_tensors(&cfg);
  ts.push_back({"decoder.2.attn.extra_bias", "F32", {4}, std::vector<uint8_t>(16, 0)});
  expect_convert_refuses(write_safetensors("extra", ts, cfg), "decoder.2.attn.extra_bias");
}

TEST(BadCheckpoint, MisShapedTensorIsNamed) {
  std::string cfg;
  auto ts = golden_tensors(&cfg);
  for (auto& t : ts)
    if (t.name == "encoder.blocks.1.mlp.fc1.weight") std::swap(t.shape[0], t.shape[1]);
  expect_convert_refuses(write_safetensors("shape", ts, cfg), "encoder.blocks.1.mlp.fc1.weight");
}

TEST(BadCheckpoint, UnsupportedDtypeIsNamed) {
  std::string cfg;
  auto ts = golden_tensors(&cfg);
  for (auto& t : ts)
    if (t.name == "encoder.norm.weight") {
      t.dtype = "I32";  // same byte size as F32
    }
  expect_convert_refuses(write_safetensors("dtype", ts, cfg), "encoder.norm.weight");
}

TEST(BadCheckpoint, AuxHeadIsOptionalAndAllPoseTensorsAreChecked) {
  std::string cfg;
  auto ts = golden_tensors(&cfg);
  ts.erase(std::remove_if(ts.begin(), ts.end(),
                          [](const StTensor& t) { return t.name.rfind("pose_decoder.aux_head", 0) == 0; }),
           ts.end());
  std::string out = temp_path("noaux.ffvo");
  EXPECT_NO_THROW(convert_checkpoint(write_safetensors("noaux", ts, cfg), "", out, ConvertOptions{}));
  const std::string victim = "pose_decoder.stages.1.temporal.ls2.gamma";
  ts.erase(std::remove_if(ts.begin(), ts.end(), [&](const StTensor& t) { return t.name == victim; }),
           ts.end());
  expect_convert_refuses(write_safetensors("nopose", ts, cfg), victim);
}

// Rewrites the f32 blob with one tensor dropped or replaced.
std::string edited_blob(const std::string& name, const std::string& drop,
                        const std::string& retype_to_s8) {
  Blob src(tiny_blob(Precision::F32));
  quant::BlobWriter w;
  for (const auto& kv : src.metadata()) w.set_meta(kv.first, kv.second);
  for (const auto& t : src.tensors()) {
    if (t.name == drop) continue;
    quant::BlobTensorSpec s;
    s.name = t.name;
    s.dtype = t.dtype;
    s.shape.assign(t.dims, t.dims + t.ndim);
    if (t.name == retype_to_s8) {
      s.dtype = DType::S8;
      w.add_owned(s, std::vector<uint8_t>(size_t(t.numel()), 1));
      continue;
    }
    w.add_copy(s, t.data, t.size);
  }
  std::string path = temp_path(name + ".ffvo");
  w.write(path);
  return path;
}

void expect_model_refuses(const std::string& blob, const std::string& tensor) {
  try {
    Model net(blob);
    FAIL() << "loaded a bad blob (" << tensor << ")";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(tensor), std::string::npos) << e.what();
  }
}

TEST(BadBlob, MissingAndWrongDtypeTensorsAreNamed) {
  expect_model_refuses(edited_blob("blob_missing", "decoder.1.ls2.gamma", ""), "decoder.1.ls2.gamma");
  expect_model_refuses(edited_blob("blob_dtype", "", "encoder.norm.bias"), "encoder.norm.bias");
}

TEST(BadFrames, UnreadableMixedAndTooSmallFramesNameTheFile) {
  std::string good = temp_path("good.png"), small = temp_path("small.png");
  std::string other = temp_path("other.png"), junk = temp_path("junk.png");
  RgbImage img;
  img.width = 112;
  img.height = 42;
  img.rgb.assign(size_t(112 * 42 * 3), 100);
  write_png(good, img);
  RgbImage o = img;
  o.width = 98;
  o.rgb.resize(size_t(98 * 42 * 3));
  write_png(other, o);
  RgbImage s = img;
  s.width = 56;
  s.height = 14;
  s.rgb.resize(size_t(56 * 14 * 3));
  write_png(small, s);
  { std::ofstream(junk) << "this is not an image"; }
  FrameRequirements req;
  req.min_patch_rows = 2;
  req.min_patch_cols = 7;
  auto expect_named = [&](const std::vector<std::string>& files, const std::string& name,
                          SizeRule rule) {
    try {
      load_frames(files, rule, req);
      FAIL() << "accepted " << name;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  expect_named({good, junk}, junk, SizeRule::Width518);
  expect_named({good, temp_path("absent.png")}, temp_path("absent.png"), SizeRule::Width518);
  expect_named({good, other}, other, SizeRule::Width518);
  // 56x14 at the 518 rule -> 518x126 (9x37 patches) is fine; keep the size: use a model-side check.
  EXPECT_THROW(check_frame_size(small, {56, 14}, req), Error);
  try {
    check_frame_size(small, {56, 14}, req);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(small), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("56x14"), std::string::npos) << e.what();
  }
  FrameBatch b = load_frames({good, good}, SizeRule::Width518, req);
  EXPECT_EQ(b.count, 2);
  EXPECT_EQ(b.size.width, 518);
}

TEST(BadFrames, ModelRefusesFramesSmallerThanTheCameraGrid) {
  Model net(tiny_blob(Precision::F32));
  std::vector<float> img(size_t(3 * 28 * 84), 0.5f);  // 2x6 patches < 2x7 camera grid
  try {
    net.run(img.data(), 1, 28, 84);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("84x28"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ffvo::model
