// BlobWriter -> Blob round trips: every dtype, odd and empty shapes, the 4 KiB alignment of
// large tensors, KV metadata, quantization companions, opaque packed layouts, and zero-copy
// pointers that equal mapping + offset.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "ffvo/quant/blob_writer.h"
#include "ffvo/quant/int8.h"
#include "ffvo/runtime/blob.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"

using namespace ffvo;
using namespace ffvo::quant;

namespace {

std::string tmp_path(const std::string& name) {
  return std::string(::testing::TempDir()) + "ffvo_blob_rt_" + std::to_string(::getpid()) + "_" +
         name;
}

std::vector<uint8_t> random_bytes(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> v(n);
  for (auto& b : v) b = uint8_t(rng());
  return v;
}

int64_t numel(const std::vector<int64_t>& s) {
  int64_t n = 1;
  for (int64_t d : s) n *= d;
  return n;
}

}  // namespace

TEST(BlobRoundTrip, EveryDtypeAndShape) {
  const DType dtypes[] = {DType::F32, DType::F16, DType::BF16, DType::S8, DType::U8, DType::S32};
  const std::vector<std::vector<int64_t>> shapes = {
      {}, {1}, {7}, {3, 5}, {2, 3, 5}, {3, 1, 7, 11}, {0}, {4, 0}, {1, 1, 1, 1}};
  BlobWriter w;
  struct Want { std::string name; DType dt; std::vector<int64_t> shape; std::vector<uint8_t> bytes; };
  std::vector<Want> want;
  uint32_t seed = 1;
  for (DType dt : dtypes)
    for (const auto& s : shapes) {
      std::string name = std::string("t.") + dtype_name(dt) + "." + std::to_string(want.size());
      auto bytes = random_bytes(size_t(numel(s)) * dtype_size(dt), seed++);
      w.add_copy({name, dt, s}, bytes.data(), bytes.size());
      want.push_back({name, dt, s, bytes});
    }
  Json cfg = Json::object();
  cfg["depth"] = 2;
  cfg["dim"] = 64;
  cfg["ln_eps"] = 1e-6;
  w.set_meta(kBlobKeyConfig, cfg.dump());
  w.set_meta(kBlobKeyConverterVersion, "test 1.0");
  w.set_meta(kBlobKeySourceHash, "sha256:00ff");
  w.set_meta(kBlobKeyConverterVersion, "test 1.1");  // replaces, keeps its place
  w.set_meta("empty", "");

  std::string p = tmp_path("all.ffvo");
  uint64_t size = w.write(p);
  struct stat st;
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  EXPECT_EQ(uint64_t(st.st_size), size);

  Blob b(p, BlobOpenOptions{true, true});
  EXPECT_EQ(b.header().version, kBlobFormatVersion);
  EXPECT_EQ(b.header().alignment, 64u);
  EXPECT_EQ(b.header().file_size, size);
  ASSERT_EQ(b.n_tensors(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    const BlobTensor& t = b.tensor(i);  // written in the order added
    SCOPED_TRACE(t.name);
    EXPECT_EQ(t.name, want[i].name);
    EXPECT_EQ(t.dtype, want[i].dt);
    EXPECT_EQ(t.layout, "ROWMAJOR");
    ASSERT_EQ(size_t(t.ndim), want[i].shape.size());
    for (int d = 0; d < t.ndim; ++d) EXPECT_EQ(t.dims[d], want[i].shape[size_t(d)]);
    EXPECT_EQ(t.size, want[i].bytes.size());
    EXPECT_EQ(t.offset % 64, 0u);
    EXPECT_EQ(static_cast<const uint8_t*>(t.data), b.mapping() + t.offset);
    if (!want[i].bytes.empty()) {  // memcmp must not see the null data() of an empty vector
      EXPECT_EQ(std::memcmp(t.data, want[i].bytes.data(), want[i].bytes.size()), 0);
    }
    EXPECT_EQ(&b.get(t.name), &t);
    EXPECT_EQ(t.view().numel(), numel(want[i].shape));
  }
  ASSERT_EQ(b.metadata().size(), 4u);
  EXPECT_EQ(b.metadata()[0].first, "config");
  EXPECT_EQ(b.metadata()[1].second, "test 1.1");
  EXPECT_EQ(b.meta("empty"), "");
  EXPECT_EQ(b.meta_json(kBlobKeyConfig), cfg);
  ::unlink(p.c_str());
}

TEST(BlobRoundTrip, LargeTensorsStartOnPages) {
  BlobWriter w;
  auto small = random_bytes(100, 1);
  auto big = random_bytes((1u << 20) + 12, 2);       // >= 1 MiB: 4 KiB aligned
  auto almost = random_bytes((1u << 20) - 4, 3);     // just under: 64 B aligned is enough
  w.add_copy({"a", DType::U8, {100}}, small.data(), small.size());
  w.add_borrowed({"big", DType::U8, {int64_t(big.size())}}, big.data(), big.size());
  w.add_owned({"almost", DType::S32, {int64_t(almost.size() / 4)}}, std::vector<uint8_t>(almost));
  w.add_copy({"b", DType::U8, {100}}, small.data(), small.size());
  std::string p = tmp_path("big.ffvo");
  w.write(p);
  Blob b(p);
  b.verify_all();
  EXPECT_EQ(b.get("big").offset % 4096, 0u);
  EXPECT_EQ(b.get("a").offset % 4096, 0u);  // first tensor: the data section starts on a page
  EXPECT_EQ(b.get("almost").offset % 64, 0u);
  EXPECT_EQ(b.get("b").offset % 64, 0u);
  EXPECT_EQ(std::memcmp(b.get("big").data, big.data(), big.size()), 0);
  EXPECT_EQ(std::memcmp(b.get("almost").data, almost.data(), almost.size()), 0);
  // Tensors follow each other tightly (no 4 KiB padding for small ones).
  EXPECT_LT(b.get("b").offset - (b.get("almost").offset + b.get("almost").size), 64u);
  b.release(b.get("big"));  // drops pages; data still readable from the file
  EXPECT_EQ(std::memcmp(b.get("big").data, big.data(), big.size()), 0);
  ::unlink(p.c_str());
}

TEST(BlobRoundTrip, QuantizedWeightsWithCompanions) {
  const int64_t rows = 5, cols = 9;
  std::vector<float> wf(size_t(rows * cols));
  for (size_t i = 0; i < wf.size(); ++i) wf[i] = std::sin(float(i)) * float(i % 7 + 1);
  Int8Weights q = quantize_per_channel_s8("w", wf.data(), rows, cols);
  BlobWriter w;
  // The scale is added after the weight that names it: names are resolved at write().
  w.add_copy({"w", DType::S8, {rows, cols}, "ROWMAJOR", "w.scale"}, q.q.data(), q.q.size());
  w.add_copy({"w.scale", DType::F32, {rows}}, q.scale.data(), q.scale.size() * 4);
  std::vector<float> gs(size_t(rows * 3)), zp(size_t(rows * 3), 0);
  w.add_copy({"g", DType::S8, {rows, cols}, "ROWMAJOR", "g.scale", "g.zero", 4}, q.q.data(),
             q.q.size());
  w.add_copy({"g.scale", DType::F32, {rows, 3}}, gs.data(), gs.size() * 4);
  w.add_copy({"g.zero", DType::F32, {rows * 3}}, zp.data(), zp.size() * 4);
  // An opaque packed layout: its byte size is its own business.
  auto panel = random_bytes(1000, 9);
  w.add_copy({"w.packed", DType::S8, {rows, cols}, "PACK_S8_NR64_K4_V1"}, panel.data(), panel.size());
  std::string p = tmp_path("q.ffvo");
  w.write(p);
  Blob b(p);
  const BlobTensor& t = b.get("w");
  ASSERT_TRUE(t.quantized());
  ASSERT_NE(b.scale_of(t), nullptr);
  EXPECT_EQ(b.scale_of(t)->name, "w.scale");
  EXPECT_EQ(b.zero_point_of(t), nullptr);
  EXPECT_EQ(std::memcmp(b.scale_of(t)->data, q.scale.data(), q.scale.size() * 4), 0);
  const BlobTensor& g = b.get("g");
  EXPECT_EQ(g.group_size, 4u);
  EXPECT_EQ(g.quant_flags, kBlobQuantZeroPoint);
  EXPECT_EQ(b.zero_point_of(g)->name, "g.zero");
  const BlobTensor& pk = b.get("w.packed");
  EXPECT_EQ(pk.layout, "PACK_S8_NR64_K4_V1");
  EXPECT_FALSE(pk.row_major());
  EXPECT_EQ(pk.size, 1000u);
  ::unlink(p.c_str());
}

TEST(BlobRoundTrip, EmptyBlob) {
  BlobWriter w;
  std::string p = tmp_path("empty.ffvo");
  w.write(p);
  Blob b(p);
  EXPECT_EQ(b.n_tensors(), 0u);
  EXPECT_TRUE(b.metadata().empty());
  ::unlink(p.c_str());
}

namespace {
std::string writer_error(const std::function<void(BlobWriter&)>& fill, bool write = false) {
  try {
    BlobWriter w;
    fill(w);
    if (write) w.write(tmp_path("never.ffvo"));
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(BlobWriter, RefusesBadTensors) {
  float f[6] = {};
  EXPECT_EQ(writer_error([&](BlobWriter& w) {
              w.add_copy({"a", DType::F32, {2, 3}}, f, 24);
              w.add_copy({"a", DType::F32, {2, 3}}, f, 24);
            }),
            "blob writer: duplicate tensor 'a'");
  EXPECT_EQ(writer_error([&](BlobWriter& w) { w.add_copy({"a", DType::F32, {2, 3}}, f, 20); }),
            "tensor 'a': 20 bytes given, but 6 elements of f32 need 24");
  EXPECT_EQ(writer_error([&](BlobWriter& w) { w.add_copy({"a", DType::F32, {1, 1, 1, 1, 6}}, f, 24); }),
            "tensor 'a': 5 dimensions (at most 4)");
  EXPECT_EQ(writer_error([&](BlobWriter& w) { w.add_copy({"a", DType::F32, {-1}}, f, 0); }),
            "tensor 'a': negative dimension -1");
  EXPECT_EQ(writer_error([&](BlobWriter& w) { w.add_copy({"", DType::F32, {1}}, f, 4); }),
            "blob writer: a tensor has an empty name");
  EXPECT_EQ(writer_error([&](BlobWriter& w) { w.add_copy({"a", DType::F32, {1}, "rowmajor"}, f, 4); }),
            "tensor 'a': invalid layout tag 'rowmajor' (1-64 characters from A-Z, 0-9, _)");
  std::string p = tmp_path("never.ffvo");
  EXPECT_EQ(writer_error([&](BlobWriter& w) {
              w.add_copy({"a", DType::S8, {2, 3}, "ROWMAJOR", "a.scale"}, f, 6);
            }, true),
            p + ": tensor 'a': its scale tensor 'a.scale' was not added");
  EXPECT_EQ(writer_error([&](BlobWriter& w) {
              w.add_copy({"a", DType::S8, {2, 3}, "ROWMAJOR", "a.scale"}, f, 6);
              w.add_copy({"a.scale", DType::F32, {3}}, f, 12);
            }, true),
            p + ": tensor 'a': its scale tensor 'a.scale' has 3 elements, expected 2");
  EXPECT_EQ(writer_error([&](BlobWriter& w) {
              w.add_copy({"a", DType::S8, {2, 3}, "ROWMAJOR", "a.scale"}, f, 6);
              w.add_copy({"a.scale", DType::S8, {2}}, f, 2);
            }, true),
            p + ": tensor 'a': its scale tensor 'a.scale' must be f32, f16 or bf16");
  EXPECT_EQ(::access(p.c_str(), F_OK), -1);  // nothing was left behind
}

TEST(BlobWriter, FailedWriteLeavesNothing) {
  BlobWriter w;
  float f[2] = {1, 2};
  w.add_copy({"a", DType::F32, {2}}, f, 8);
  std::string dir = tmp_path("no_such_dir");
  std::string e;
  try {
    w.write(dir + "/m.ffvo");
  } catch (const Error& x) {
    e = x.what();
  }
  EXPECT_NE(e.find(dir + "/m.ffvo: cannot create"), std::string::npos) << e;
}
