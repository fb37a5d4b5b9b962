// Chunk store: round trip (f32 and f16 points), and every kind of damage is an error naming
// the file: flipped byte, truncation, a listed file missing, a mismatched manifest.
#include "ffvo/postopt/chunk_store.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>

#include "ffvo/runtime/crc32c.h"
#include "ffvo/runtime/error.h"

using namespace ffvo::postopt;

namespace {

std::string fresh_dir(const std::string& name) {
  std::string d = testing::TempDir() + "/chunks_" + std::to_string(getpid()) + "_" + name;
  std::string cmd = "rm -rf '" + d + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return d;
}

ChunkData make_chunk(int64_t id, int64_t first, int n, bool colors) {
  std::mt19937 rng(unsigned(id + 7));
  std::normal_distribution<float> g(0.f, 1.f);
  ChunkData c;
  c.id = id;
  c.height = 3;
  c.width = 5;
  c.feature_dim = 4;
  for (int i = 0; i < n; ++i) {
    c.frames.push_back(first + i);
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitY()).toRotationMatrix();
    p.translation() = Eigen::Vector3d(0.5 * i, 0.1, 1.5 * i);
    c.poses.push_back(p);
  }
  c.points.resize(size_t(n) * c.pixels() * 3);
  for (auto& v : c.points) v = g(rng) * 10.f;
  c.conf_logits.resize(size_t(n) * c.pixels());
  for (auto& v : c.conf_logits) v = g(rng);
  c.features.resize(size_t(n) * 4);
  for (auto& v : c.features) v = g(rng);
  if (colors) c.colors.assign(size_t(n) * c.pixels() * 3, 200);
  return c;
}

ChunkRunInfo info() {
  ChunkRunInfo r;
  r.n_frames = 100;
  r.chunk_size = 6;
  r.overlap = 2;
  r.source = "test";
  r.model = "simulated";
  return r;
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ffvo::Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ffvo::Error thrown";
  return "";
}

void poke_byte(const std::string& path, long offset_from_end) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(0, std::ios::end);
  long size = long(f.tellg());
  f.seekg(size - offset_from_end);
  char c;
  f.read(&c, 1);
  c ^= 0x5a;
  f.seekp(size - offset_from_end);
  f.write(&c, 1);
}

}  // namespace

TEST(ChunkStore, RoundTripF32AndF16) {
  std::string d = fresh_dir("rt");
  ChunkStore s = ChunkStore::create(d, info());
  ChunkData a = make_chunk(0, 0, 6, true), b = make_chunk(1, 4, 6, false);
  s.put(a, PointStorage::kF32);
  s.put(b, PointStorage::kF16);
  ChunkStore r = ChunkStore::open(d);
  ASSERT_EQ(r.entries().size(), 2u);
  EXPECT_EQ(r.info().chunk_size, 6);
  ChunkData a2 = r.read(ChunkKind::kSequential, 0);
  EXPECT_EQ(a2.frames, a.frames);
  EXPECT_EQ(a2.points, a.points);  // f32 exact
  EXPECT_EQ(a2.conf_logits, a.conf_logits);
  EXPECT_EQ(a2.features, a.features);
  EXPECT_EQ(a2.colors, a.colors);
  for (size_t i = 0; i < a.n_frames(); ++i) EXPECT_EQ(a2.poses[i].matrix(), a.poses[i].matrix());
  ChunkData b2 = r.read(ChunkKind::kSequential, 1);
  ASSERT_EQ(b2.points.size(), b.points.size());
  for (size_t i = 0; i < b.points.size(); ++i)  // f16: 11-bit mantissa
    EXPECT_NEAR(b2.points[i], b.points[i], std::abs(b.points[i]) * 1e-3 + 1e-4);
  EXPECT_TRUE(b2.colors.empty());
  ChunkData meta = r.read(ChunkKind::kSequential, 1, kChunkMeta);
  EXPECT_TRUE(meta.points.empty());
  EXPECT_EQ(meta.features, b.features);
  // A world point is the pose applied to the local point.
  Eigen::Vector3d w = a2.world_point(2, 7);
  const float* l = &a.points[(2 * a.pixels() + 7) * 3];
  EXPECT_LT((w - a.poses[2] * Eigen::Vector3d(l[0], l[1], l[2])).norm(), 1e-12);
}

TEST(ChunkStore, DamagedByteNamesFileAndSection) {
  std::string d = fresh_dir("dmg");
  ChunkStore s = ChunkStore::create(d, info());
  s.put(make_chunk(0, 0, 6, false), PointStorage::kF32);
  std::string f = d + "/chunk_000000.ffc";
  poke_byte(f, 70);  // inside the last section (conf_logits, 360 bytes + padding)
  ChunkStore r = ChunkStore::open(d);
  std::string msg = error_of([&] { r.read(ChunkKind::kSequential, 0); });
  EXPECT_NE(msg.find(f), std::string::npos) << msg;
  EXPECT_NE(msg.find("checksum"), std::string::npos) << msg;
  EXPECT_NE(msg.find("conf_logits"), std::string::npos) << msg;
  // Meta-only reads skip the damaged section.
  EXPECT_NO_THROW(r.read(ChunkKind::kSequential, 0, kChunkMeta));
}

TEST(ChunkStore, TruncatedAndMissingFiles) {
  std::string d = fresh_dir("trunc");
  ChunkStore s = ChunkStore::create(d, info());
  s.put(make_chunk(0, 0, 6, false), PointStorage::kF32);
  s.put(make_chunk(1, 4, 6, false), PointStorage::kF32);
  std::string f0 = d + "/chunk_000000.ffc", f1 = d + "/chunk_000001.ffc";
  ASSERT_EQ(::truncate(f1.c_str(), 300), 0);
  std::string msg = error_of([&] { ChunkStore::open(d); });
  EXPECT_NE(msg.find(f1), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  // The file itself also refuses to load, whatever the manifest says.
  msg = error_of([&] { read_chunk_file(f1); });
  EXPECT_NE(msg.find(f1), std::string::npos) << msg;
  std::remove(f0.c_str());
  msg = error_of([&] { ChunkStore::open(d); });
  EXPECT_NE(msg.find(f0), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing"), std::string::npos) << msg;
  msg = error_of([&] { ChunkStore::open(d + "/nope"); });
  EXPECT_NE(msg.find("manifest.json"), std::string::npos) << msg;
}

TEST(ChunkStore, UnlistedHalfWrittenFileIsIgnoredAndResumeChecksRun) {
  std::string d = fresh_dir("resume");
  ChunkStore s = ChunkStore::create(d, info());
  s.put(make_chunk(0, 0, 6, false), PointStorage::kF16);
  // A crash after the chunk file but before the manifest: a complete-looking file, unlisted.
  { std::ofstream(d + "/chunk_000001.ffc") << "FFVOCHK1 garbage"; }
  ChunkStore r = ChunkStore::create(d, info(), /*resume=*/true);
  EXPECT_EQ(r.entries().size(), 1u);
  ChunkRunInfo other = info();
  other.overlap = 3;
  std::string msg = error_of([&] { ChunkStore::create(d, other, true); });
  EXPECT_NE(msg.find("manifest.json"), std::string::npos) << msg;
  r.put(make_chunk(1, 4, 6, false), PointStorage::kF16);  // replaces the junk
  EXPECT_EQ(ChunkStore::open(d).read(ChunkKind::kSequential, 1).n_frames(), 6u);
}

TEST(ChunkStore, RejectsInconsistentChunks) {
  std::string d = fresh_dir("bad");
  ChunkStore s = ChunkStore::create(d, info());
  ChunkData c = make_chunk(0, 0, 6, false);
  c.features.pop_back();
  EXPECT_NE(error_of([&] { s.put(c); }).find("features"), std::string::npos);
  c = make_chunk(0, 98, 6, false);  // frames 98..103 beyond the run's 100
  EXPECT_NE(error_of([&] { s.put(c); }).find("beyond"), std::string::npos);
  c = make_chunk(0, 0, 6, false);
  c.poses[3].matrix()(0, 3) = std::nan("");
  EXPECT_NE(error_of([&] { s.put(c); }).find("pose 3"), std::string::npos);
  EXPECT_NE(error_of([] { ChunkStore::create("/tmp/x", ChunkRunInfo{10, 5, 5, "", ""}); }).find("overlap"),
            std::string::npos);
}

namespace {

// Replaces `from` by `to` in a chunk file's JSON header and re-seals it (length and CRC), so that
// the reader's checks past the checksum are what is tested. The writer leaves 256 bytes of room.
void edit_header(const std::string& path, const std::string& from, const std::string& to) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  char pre[16];
  f.read(pre, 16);
  uint32_t n;
  std::memcpy(&n, pre + 8, 4);
  std::string h(n, '\0');
  f.read(&h[0], n);
  const size_t at = h.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  h.replace(at, from.size(), to);
  n = uint32_t(h.size());
  const uint32_t crc = ffvo::crc32c(h.data(), h.size());
  std::memcpy(pre + 8, &n, 4);
  std::memcpy(pre + 12, &crc, 4);
  f.seekp(0);
  f.write(pre, 16);
  f.write(h.data(), std::streamsize(h.size()));
}

}  // namespace

// Sizes beyond what the structs hold are errors naming the file: a shape whose product
// overflowed int64 (undefined behaviour) and ints that were narrowed (fuzz/fuzz_chunk_file).
TEST(ChunkStore, HeaderSizesOutOfRangeAreErrors) {
  std::string d = fresh_dir("range");
  ChunkStore s = ChunkStore::create(d, info());
  s.put(make_chunk(0, 0, 6, false), PointStorage::kF16);
  const std::string p = d + "/chunk_000000.ffc";
  const std::string copy = d + "/copy.ffc";
  auto fresh_copy = [&] {
    std::ifstream in(p, std::ios::binary);
    std::ofstream(copy, std::ios::binary) << in.rdbuf();
  };
  fresh_copy();
  edit_header(copy, "\"shape\":[6]", "\"shape\":[4294967296,4294967296,6]");
  std::string msg = error_of([&] { read_chunk_file(copy); });
  EXPECT_NE(msg.find(copy), std::string::npos) << msg;
  EXPECT_NE(msg.find("larger than the file"), std::string::npos) << msg;
  fresh_copy();
  edit_header(copy, "\"height\":3", "\"height\":4294967299");  // was read as 3
  msg = error_of([&] { read_chunk_file(copy); });
  EXPECT_NE(msg.find("height"), std::string::npos) << msg;
  EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
  fresh_copy();
  edit_header(copy, "\"width\":5", "\"width\":2147483647");
  edit_header(copy, "\"height\":3", "\"height\":2147483647");
  msg = error_of([&] { read_chunk_file(copy); });
  EXPECT_NE(msg.find("too large"), std::string::npos) << msg;

  // The manifest's chunk size is an int: 4294967302 must not be read as 6 and match the run.
  std::ifstream in(d + "/manifest.json");
  std::string m((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = m.find("\"chunk_size\": 6");
  ASSERT_NE(at, std::string::npos) << m;
  m.replace(at, 15, "\"chunk_size\": 4294967302");
  std::ofstream(d + "/manifest.json") << m;
  msg = error_of([&] { ChunkStore::create(d, info(), true); });
  EXPECT_NE(msg.find("manifest.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("chunk_size"), std::string::npos) << msg;
}
