// Run defaults in blob metadata (model/run_defaults.h) and the metadata-only rewrite
// (quant/blob_rewrite.h): a blob without the keys reads as "none set", one with them reads back
// exactly, bad values are refused naming the file and the key, and a rewrite carries every tensor
// over byte for byte (dtype, shape, layout tag, companions, order), in place or to a new file.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "ffvo/model/run_defaults.h"
#include "ffvo/quant/blob_rewrite.h"
#include "ffvo/quant/blob_writer.h"
#include "ffvo/runtime/blob.h"
#include "ffvo/runtime/error.h"

namespace ffvo::model {
namespace {

std::string tmp_path(const std::string& name) {
  return std::string(::testing::TempDir()) + "ffvo_run_defaults_" + std::to_string(::getpid()) + "_" + name;
}

std::vector<uint8_t> random_bytes(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> v(n);
  for (auto& b : v) b = uint8_t(rng());
  return v;
}

// A small blob like a converted one: a config with the patch size, a quantized weight with its
// scale companion, an opaque packed tensor and a large (page-aligned) tensor.
std::string write_blob(const std::string& name, const std::vector<std::pair<std::string, std::string>>& extra_kv) {
  quant::BlobWriter w;
  w.set_meta(kBlobKeyConfig, "{\"patch_size\": 14}");
  w.set_meta(kBlobKeyConverterVersion, "test");
  for (const auto& kv : extra_kv) w.set_meta(kv.first, kv.second);
  auto q = random_bytes(64 * 32, 1), s = random_bytes(64 * 4, 2), p = random_bytes(1000, 3),
       big = random_bytes(size_t(1) << 20, 4);
  w.add_copy({"w.q", DType::S8, {64, 32}, "ROWMAJOR", "w.scale"}, q.data(), q.size());
  w.add_copy({"w.scale", DType::F32, {64}}, s.data(), s.size());
  w.add_copy({"w.packed", DType::S8, {16, 40}, "PACK_TEST_V1"}, p.data(), p.size());
  w.add_copy({"big", DType::F32, {int64_t(1) << 18}}, big.data(), big.size());
  std::string path = tmp_path(name);
  w.write(path);
  return path;
}

void expect_same_tensors(const Blob& a, const Blob& b) {
  ASSERT_EQ(a.n_tensors(), b.n_tensors());
  for (size_t i = 0; i < a.n_tensors(); ++i) {
    const BlobTensor &x = a.tensor(i), &y = b.tensor(i);
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.dtype, y.dtype) << x.name;
    EXPECT_EQ(x.layout, y.layout) << x.name;
    EXPECT_EQ(x.shape_string(), y.shape_string()) << x.name;
    EXPECT_EQ(x.scale_index, y.scale_index) << x.name;
    EXPECT_EQ(x.zero_index, y.zero_index) << x.name;
    EXPECT_EQ(x.group_size, y.group_size) << x.name;
    EXPECT_EQ(x.crc32c, y.crc32c) << x.name;
    ASSERT_EQ(x.size, y.size) << x.name;
    EXPECT_EQ(std::memcmp(x.data, y.data, size_t(x.size)), 0) << x.name;
  }
}

TEST(RunDefaults, ABlobWithoutTheKeysHasNone) {
  std::string p = write_blob("none.ffvo", {});
  RunDefaults d = read_run_defaults(Blob(p));
  EXPECT_FALSE(d.any());
  EXPECT_FALSE(d.input_width || d.chunk || d.overlap || d.conf);
  ::unlink(p.c_str());
}

TEST(RunDefaults, KeysReadBackExactly) {
  RunDefaults want;
  want.input_width = 224;
  want.chunk = 24;
  want.overlap = 12;
  want.conf = 0.03;
  auto kv = run_defaults_kv(want);
  ASSERT_EQ(kv.size(), 4u);
  EXPECT_EQ(kv[0], std::make_pair(std::string(kBlobKeyNativeWidth), std::string("224")));
  EXPECT_EQ(kv[3], std::make_pair(std::string(kBlobKeyDefaultConf), std::string("0.03")));  // shortest text
  std::string p = write_blob("all.ffvo", kv);
  RunDefaults d = read_run_defaults(Blob(p));
  EXPECT_EQ(d.input_width, 224);
  EXPECT_EQ(d.chunk, 24);
  EXPECT_EQ(d.overlap, 12);
  ASSERT_TRUE(d.conf);
  EXPECT_EQ(*d.conf, 0.03);  // the same double as the flag's text parses to
  ::unlink(p.c_str());
}

TEST(RunDefaults, SomeKeysOnly) {
  std::string p = write_blob("some.ffvo", {{kBlobKeyNativeWidth, "112"}});
  RunDefaults d = read_run_defaults(Blob(p));
  EXPECT_EQ(d.input_width, 112);
  EXPECT_FALSE(d.chunk || d.overlap || d.conf);
  ::unlink(p.c_str());
}

void expect_refused(const std::vector<std::pair<std::string, std::string>>& kv, const std::string& key,
                    const std::string& problem) {
  std::string p = write_blob("bad.ffvo", kv);
  try {
    read_run_defaults(Blob(p));
    ADD_FAILURE() << key << ": accepted";
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find(p), std::string::npos) << m;
    EXPECT_NE(m.find(key), std::string::npos) << m;
    EXPECT_NE(m.find(problem), std::string::npos) << m;
  }
  ::unlink(p.c_str());
}

TEST(RunDefaults, BadValuesAreRefusedNamingFileAndKey) {
  expect_refused({{kBlobKeyNativeWidth, "224px"}}, kBlobKeyNativeWidth, "not an integer");
  expect_refused({{kBlobKeyNativeWidth, ""}}, kBlobKeyNativeWidth, "not an integer");
  expect_refused({{kBlobKeyNativeWidth, "100"}}, kBlobKeyNativeWidth, "not a multiple of the patch size 14");
  expect_refused({{kBlobKeyNativeWidth, "0"}}, kBlobKeyNativeWidth, "outside");
  expect_refused({{kBlobKeyDefaultChunk, "1"}}, kBlobKeyDefaultChunk, "outside");
  expect_refused({{kBlobKeyDefaultOverlap, "-1"}}, kBlobKeyDefaultOverlap, "negative");
  expect_refused({{kBlobKeyDefaultChunk, "24"}, {kBlobKeyDefaultOverlap, "13"}}, kBlobKeyDefaultOverlap,
                 "more than half");
  expect_refused({{kBlobKeyDefaultConf, "nan"}}, kBlobKeyDefaultConf, "not a number");
  expect_refused({{kBlobKeyDefaultConf, "1"}}, kBlobKeyDefaultConf, "outside [0, 1)");
}

TEST(RunDefaults, MergeTakesTheGivenFields) {
  RunDefaults base, over;
  base.input_width = 224;
  base.chunk = 24;
  over.chunk = 16;
  over.conf = 0.5;
  RunDefaults m = merge_run_defaults(over, base);
  EXPECT_EQ(m.input_width, 224);
  EXPECT_EQ(m.chunk, 16);
  EXPECT_FALSE(m.overlap);
  EXPECT_EQ(m.conf, 0.5);
}

TEST(BlobRewrite, AddsKeysAndKeepsEveryTensorByteForByte) {
  std::string a = write_blob("src.ffvo", {});
  std::string b = tmp_path("dst.ffvo");
  RunDefaults d;
  d.input_width = 224;
  d.chunk = 24;
  quant::rewrite_blob_metadata(a, b, run_defaults_kv(d));
  Blob x(a), y(b, BlobOpenOptions{true, false});  // y: every crc32c checked at open
  expect_same_tensors(x, y);
  EXPECT_EQ(*y.find_meta(kBlobKeyConfig), *x.find_meta(kBlobKeyConfig));
  EXPECT_EQ(*y.find_meta(kBlobKeyConverterVersion), "test");
  EXPECT_EQ(y.metadata().size(), x.metadata().size() + 2);
  RunDefaults r = read_run_defaults(y);
  EXPECT_EQ(r.input_width, 224);
  EXPECT_EQ(r.chunk, 24);
  EXPECT_FALSE(r.overlap);
  ::unlink(a.c_str());
  ::unlink(b.c_str());
}

TEST(BlobRewrite, InPlaceReplacesAKeyAndKeepsItsPlace) {
  std::string a = write_blob("inplace.ffvo", {{kBlobKeyDefaultChunk, "24"}});
  std::string copy = tmp_path("inplace_before.ffvo");
  quant::rewrite_blob_metadata(a, copy, {});  // a plain copy to compare against
  quant::rewrite_blob_metadata(a, a, {{kBlobKeyDefaultChunk, "36"}});
  Blob before(copy), after(a, BlobOpenOptions{true, false});
  expect_same_tensors(before, after);
  ASSERT_EQ(after.metadata().size(), before.metadata().size());
  for (size_t i = 0; i < before.metadata().size(); ++i)
    EXPECT_EQ(after.metadata()[i].first, before.metadata()[i].first);
  EXPECT_EQ(read_run_defaults(after).chunk, 36);
  ::unlink(a.c_str());
  ::unlink(copy.c_str());
}

TEST(BlobRewrite, ADamagedTensorIsRefusedNotCopied) {
  std::string a = write_blob("damaged.ffvo", {});
  uint64_t off = 0;
  {
    Blob b(a);
    off = b.get("w.q").offset;
  }
  FILE* f = std::fopen(a.c_str(), "r+b");
  ASSERT_NE(f, nullptr);
  std::fseek(f, long(off), SEEK_SET);
  int c = std::fgetc(f);
  std::fseek(f, long(off), SEEK_SET);
  std::fputc(c ^ 0xff, f);
  std::fclose(f);
  std::string b = tmp_path("damaged_out.ffvo");
  try {
    quant::rewrite_blob_metadata(a, b, {{kBlobKeyNativeWidth, "224"}});
    ADD_FAILURE() << "a corrupt tensor was copied";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("w.q"), std::string::npos) << e.what();
  }
  EXPECT_NE(::access(b.c_str(), F_OK), 0) << "no output may be left behind";
  ::unlink(a.c_str());
}

}  // namespace
}  // namespace ffvo::model
