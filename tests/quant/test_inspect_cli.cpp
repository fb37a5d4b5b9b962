// `ffvo inspect` end to end: runs the built ffvo binary on a blob and a safetensors file
// written here, and on bad paths. Skipped (visibly) when the binary has not been built.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "ffvo/quant/blob_writer.h"
#include "ffvo/runtime/blob.h"
#include "ffvo/runtime/json.h"

using namespace ffvo;
using namespace ffvo::quant;

namespace {

std::string ffvo_binary() { return std::string(FFVO_BINARY_DIR) + "/tools/ffvo"; }

std::string tmp_path(const std::string& name) {
  return std::string(::testing::TempDir()) + "ffvo_inspect_" + std::to_string(::getpid()) + "_" +
         name;
}

// Runs `ffvo inspect ARGS`, returns stdout + stderr and the exit status.
std::string run(const std::string& args, int* status) {
  std::string cmd = ffvo_binary() + " inspect " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while (p && (n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  int st = p ? ::pclose(p) : -1;
  *status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

void write_raw(const std::string& path, const std::string& bytes) {
  FILE* f = std::fopen(path.c_str(), "wb");
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
}

class InspectCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::access(ffvo_binary().c_str(), X_OK) != 0)
      GTEST_SKIP() << ffvo_binary() << " not built";
  }
};

}  // namespace

TEST_F(InspectCli, BlobTextJsonAndVerify) {
  std::string p = tmp_path("m.ffvo");
  BlobWriter w;
  w.set_meta(kBlobKeyConfig, "{\"depth\":2,\"dim\":64}");
  w.set_meta(kBlobKeyConverterVersion, "test 1");
  std::vector<int8_t> q(6 * 4, 3);
  std::vector<float> s(6, 0.5f);
  w.add_copy({"blocks.0.mlp.fc1.weight", DType::S8, {6, 4}, "ROWMAJOR", "blocks.0.mlp.fc1.scale"},
             q.data(), q.size());
  w.add_copy({"blocks.0.mlp.fc1.scale", DType::F32, {6}}, s.data(), 24);
  w.write(p);
  int st = 0;
  std::string out = run(p + " --verify", &st);
  EXPECT_EQ(st, 0) << out;
  EXPECT_NE(out.find("FFVO blob, version 1"), std::string::npos) << out;
  EXPECT_NE(out.find("tensor data all 2 ok"), std::string::npos) << out;
  EXPECT_NE(out.find("\"depth\": 2"), std::string::npos) << out;  // config pretty-printed
  EXPECT_NE(out.find("converter_version: test 1"), std::string::npos) << out;
  EXPECT_NE(out.find("blocks.0.mlp.fc1.weight"), std::string::npos) << out;
  EXPECT_NE(out.find("scale=blocks.0.mlp.fc1.scale"), std::string::npos) << out;
  EXPECT_NE(out.find("[6, 4]"), std::string::npos) << out;

  out = run(p + " --json", &st);
  ASSERT_EQ(st, 0) << out;
  Json j = Json::parse(out, "inspect --json");
  EXPECT_EQ(j.get_string("format"), "ffvo");
  EXPECT_EQ(j.at("metadata").at("config").get_int("dim"), 64);
  ASSERT_EQ(j.at("tensors").size(), 2u);
  EXPECT_EQ(j.at("tensors")[0].get_string("dtype"), "s8");
  EXPECT_EQ(j.at("tensors")[0].get_string("scale"), "blocks.0.mlp.fc1.scale");
  EXPECT_EQ(j.at("tensors")[1].get_int("bytes"), 24);

  // A flipped data byte: opens, but --verify names the tensor and fails.
  Blob b(p);
  uint64_t off = b.get("blocks.0.mlp.fc1.scale").offset;
  FILE* f = std::fopen(p.c_str(), "r+b");
  std::fseek(f, long(off), SEEK_SET);
  std::fputc(0x7f, f);
  std::fclose(f);
  out = run(p, &st);
  EXPECT_EQ(st, 0) << out;
  out = run(p + " --verify", &st);
  EXPECT_EQ(st, 1) << out;
  EXPECT_NE(out.find(p + ": tensor 'blocks.0.mlp.fc1.scale' is corrupt"), std::string::npos) << out;
  ::unlink(p.c_str());
}

TEST_F(InspectCli, SafetensorsTable) {
  std::string header = R"({"__metadata__":{"format":"pt"},"w":{"dtype":"BF16","shape":[2,3],"data_offsets":[0,12]},"n":{"dtype":"I64","shape":[1],"data_offsets":[12,20]}})";
  std::string bytes(8, '\0');
  for (int i = 0; i < 8; ++i) bytes[size_t(i)] = char((header.size() >> (8 * i)) & 0xff);
  bytes += header + std::string(20, '\0');
  std::string p = tmp_path("c.safetensors");
  write_raw(p, bytes);
  int st = 0;
  std::string out = run(p, &st);
  EXPECT_EQ(st, 0) << out;
  EXPECT_NE(out.find("safetensors"), std::string::npos) << out;
  EXPECT_NE(out.find("BF16"), std::string::npos) << out;
  EXPECT_NE(out.find("I64 (unsupported)"), std::string::npos) << out;
  EXPECT_NE(out.find("format: pt"), std::string::npos) << out;
  out = run(p + " --json", &st);
  ASSERT_EQ(st, 0) << out;
  Json j = Json::parse(out, "inspect --json");
  EXPECT_EQ(j.at("tensors")[0].at("shape"), Json::parse("[2, 3]"));
  EXPECT_FALSE(j.at("tensors")[1].get_bool("supported"));
  ::unlink(p.c_str());
}

TEST_F(InspectCli, BadInputs) {
  int st = 0;
  std::string missing = tmp_path("missing.ffvo");
  std::string out = run(missing, &st);
  EXPECT_EQ(st, 1);
  EXPECT_NE(out.find(missing + ": cannot open: No such file or directory"), std::string::npos) << out;
  std::string junk = tmp_path("junk.bin");
  write_raw(junk, "this is not a model file at all");
  out = run(junk, &st);
  EXPECT_EQ(st, 1);
  EXPECT_NE(out.find(junk + ": not an FFVO blob (magic 'this is ', expected 'FFVOBLOB')"),
            std::string::npos) << out;
  ::unlink(junk.c_str());
  out = run("", &st);
  EXPECT_EQ(st, 2) << out;
  out = run(missing + " --bogus", &st);
  EXPECT_EQ(st, 2) << out;
}
