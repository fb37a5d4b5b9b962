// The blob reader against blobs built byte by byte in the test (independent of the writer in
// ffvo_quant): a valid blob reads back zero-copy, and file-level failures (missing, empty,
// directory, not a blob) give their own messages. Damage inside a blob is covered in
// tests/quant/test_blob_damage.cpp, where the writer makes the intact originals.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "ffvo/runtime/blob.h"
#include "ffvo/runtime/crc32c.h"
#include "ffvo/runtime/error.h"

using namespace ffvo;

namespace {

std::string tmp_path(const std::string& name) {
  return std::string(::testing::TempDir()) + "ffvo_blob_reader_" + std::to_string(::getpid()) +
         "_" + name;
}

void write_bytes(const std::string& path, const std::vector<uint8_t>& b) {
  FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  if (!b.empty()) {
    ASSERT_EQ(std::fwrite(b.data(), 1, b.size(), f), b.size());
  }
  std::fclose(f);
}

std::string error_of(const std::string& path, bool verify = false) {
  try {
    BlobOpenOptions o;
    o.verify_data = verify;
    Blob b(path, o);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// One f32 tensor "w" [2, 3] and one KV pair, laid out by hand.
std::vector<uint8_t> hand_blob(const float* w) {
  const std::string strings = std::string("w") + "ROWMAJOR" + "config" + "{\"depth\":2}";
  BlobHeader h;
  h.version = 1;
  h.header_size = kBlobHeaderSize;
  h.alignment = 64;
  h.n_kv = 1;
  h.n_tensors = 1;
  h.dir_offset = 128;
  h.dir_size = 128;
  h.kv_offset = 256;
  h.kv_size = 32;
  h.strings_offset = 288;
  h.strings_size = strings.size();
  h.data_offset = 4096;
  h.data_size = 24;
  h.file_size = 4096 + 24;
  std::vector<uint8_t> file(size_t(h.file_size), 0);
  BlobTensorRecord r;
  r.name_offset = 0;
  r.name_length = 1;
  r.layout_offset = 1;
  r.layout_length = 8;
  r.dtype = uint8_t(DType::F32);
  r.ndim = 2;
  r.dims[0] = 2;
  r.dims[1] = 3;
  r.data_offset = 4096;
  r.byte_size = 24;
  r.crc32c = crc32c(w, 24);
  encode_blob_tensor(r, &file[128]);
  BlobKvRecord kv;
  kv.key_offset = 9;
  kv.key_length = 6;
  kv.value_offset = 15;
  kv.value_length = strings.size() - 15;
  encode_blob_kv(kv, &file[256]);
  std::memcpy(&file[288], strings.data(), strings.size());
  std::memcpy(&file[4096], w, 24);
  h.meta_crc32c = crc32c(&file[128], 160 + strings.size());
  encode_blob_header(h, file.data());
  return file;
}

const float kW[6] = {1.5f, -2.0f, 3.25f, 0.0f, -0.5f, 7.0f};

}  // namespace

TEST(BlobReader, HandBuiltBlobReadsZeroCopy) {
  std::string p = tmp_path("hand.ffvo");
  write_bytes(p, hand_blob(kW));
  Blob b(p, BlobOpenOptions{true, false});
  ASSERT_EQ(b.n_tensors(), 1u);
  const BlobTensor& t = b.get("w");
  EXPECT_EQ(t.dtype, DType::F32);
  EXPECT_EQ(t.layout, "ROWMAJOR");
  EXPECT_EQ(t.ndim, 2);
  EXPECT_EQ(t.dims[0], 2);
  EXPECT_EQ(t.dims[1], 3);
  EXPECT_EQ(t.data, b.mapping() + 4096);
  EXPECT_EQ(std::memcmp(t.data, kW, 24), 0);
  TensorView v = t.view();
  EXPECT_EQ(v.numel(), 6);
  EXPECT_TRUE(v.contiguous());
  EXPECT_EQ(v.ptr<float>()[5], 7.0f);
  EXPECT_EQ(b.meta_json("config").get_int("depth"), 2);
  EXPECT_EQ(b.find("nope"), nullptr);
  EXPECT_EQ(b.scale_of(t), nullptr);
  EXPECT_TRUE(looks_like_blob(p));
  std::string e;
  try {
    b.get("decoder.0.attn.qkv.weight");
  } catch (const Error& err) {
    e = err.what();
  }
  EXPECT_EQ(e, p + ": no tensor 'decoder.0.attn.qkv.weight'");
  try {
    b.meta("quant_recipe");
  } catch (const Error& err) {
    e = err.what();
  }
  EXPECT_EQ(e, p + ": no metadata key 'quant_recipe'");
  ::unlink(p.c_str());
}

TEST(BlobReader, MovedBlobKeepsPointers) {
  std::string p = tmp_path("move.ffvo");
  write_bytes(p, hand_blob(kW));
  Blob a(p);
  const void* data = a.get("w").data;
  Blob b(std::move(a));
  EXPECT_EQ(b.get("w").data, data);
  b.verify(b.get("w"));
  ::unlink(p.c_str());
}

TEST(BlobReader, MissingFile) {
  std::string p = tmp_path("does_not_exist.ffvo");
  EXPECT_EQ(error_of(p), p + ": cannot open: No such file or directory");
}

TEST(BlobReader, EmptyFile) {
  std::string p = tmp_path("empty.ffvo");
  write_bytes(p, {});
  EXPECT_EQ(error_of(p), p + ": not an FFVO blob: the file is empty");
  ::unlink(p.c_str());
}

TEST(BlobReader, DirectoryInsteadOfFile) {
  std::string p = tmp_path("dir.ffvo");
  ASSERT_EQ(::mkdir(p.c_str(), 0755), 0);
  EXPECT_EQ(error_of(p), p + ": is a directory, not a file");
  EXPECT_FALSE(looks_like_blob(p));
  ::rmdir(p.c_str());
}

TEST(BlobReader, NotABlob) {
  std::string p = tmp_path("gguf.ffvo");
  std::vector<uint8_t> b = hand_blob(kW);
  std::memcpy(b.data(), "GGUF\x03\0\0\0", 8);
  write_bytes(p, b);
  EXPECT_EQ(error_of(p),
            p + ": not an FFVO blob (magic 0x4747554603000000, expected 'FFVOBLOB')");
  write_bytes(p, {'P', 'K', '\3', '\4'});
  EXPECT_EQ(error_of(p), p + ": not an FFVO blob (magic 0x504b0304, expected 'FFVOBLOB')");
  write_bytes(p, {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'});
  EXPECT_EQ(error_of(p), p + ": not an FFVO blob (magic 'hello wo', expected 'FFVOBLOB')");
  ::unlink(p.c_str());
}

TEST(BlobReader, LazyVerifyFindsCorruptData) {
  std::string p = tmp_path("corrupt.ffvo");
  std::vector<uint8_t> b = hand_blob(kW);
  b[4096 + 5] ^= 0x40;
  write_bytes(p, b);
  Blob blob(p);  // opens: data is not checked unless asked
  std::string e;
  try {
    blob.verify(blob.get("w"));
  } catch (const Error& err) {
    e = err.what();
  }
  EXPECT_NE(e.find(p + ": tensor 'w' is corrupt: crc32c 0x"), std::string::npos) << e;
  EXPECT_NE(error_of(p, true).find("tensor 'w' is corrupt"), std::string::npos);
  ::unlink(p.c_str());
}
