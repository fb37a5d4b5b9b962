// Damaged blobs: each kind of damage gives its own clear message naming the file (and the
// tensor). The intact blob comes from the writer; the damage is patched in, and where the
// test models a buggy or hostile writer rather than bit rot, the checksums are recomputed so
// that the deeper check is the one that fires. A sweep over every header and directory byte
// checks that no input crashes the reader.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include "ffvo/quant/blob_writer.h"
#include "ffvo/runtime/blob.h"
#include "ffvo/runtime/crc32c.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/thread_pool.h"

using namespace ffvo;
using namespace ffvo::quant;

namespace {

const char* kBig = "decoder.3.attn.qkv.weight";

// The sweeps below write thousands of small files: use memory-backed /dev/shm when there is one.
std::string tmp_path(const std::string& name) {
  std::string dir = ::access("/dev/shm", W_OK) == 0 ? "/dev/shm/" : ::testing::TempDir();
  return dir + "ffvo_blob_dmg_" + std::to_string(::getpid()) + "_" + name;
}

// A patchable copy of a blob file.
struct Bytes {
  std::vector<uint8_t> b;
  uint64_t get64(size_t o) const {
    uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = (v << 8) | b.at(o + size_t(i));
    return v;
  }
  void set64(size_t o, uint64_t v) {
    for (int i = 0; i < 8; ++i) b.at(o + size_t(i)) = uint8_t(v >> (8 * i));
  }
  void set32(size_t o, uint32_t v) {
    for (int i = 0; i < 4; ++i) b.at(o + size_t(i)) = uint8_t(v >> (8 * i));
  }
  size_t entry(int i) const { return size_t(get64(48)) + size_t(i) * 128; }
  // Recomputes the metadata and header checksums (as a buggy writer would have).
  void fix() {
    uint64_t d = get64(48), ds = get64(56), k = get64(32), ks = get64(40), s = get64(64),
             ss = get64(72);
    auto inside = [&](uint64_t off, uint64_t n) { return off <= b.size() && n <= b.size() - off; };
    if (inside(d, ds) && inside(k, ks) && inside(s, ss)) {
      uint32_t c = crc32c(&b[d], ds);
      c = crc32c(&b[k], ks, c);
      c = crc32c(&b[s], ss, c);
      set32(104, c);
    }
    set32(124, crc32c(b.data(), 124));
  }
};

uint32_t le32(const Bytes& x, size_t o) {
  return uint32_t(x.b[o]) | uint32_t(x.b[o + 1]) << 8 | uint32_t(x.b[o + 2]) << 16 |
         uint32_t(x.b[o + 3]) << 24;
}

class BlobDamage : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = tmp_path("m.ffvo");
    BlobWriter w;
    w.set_meta(kBlobKeyConfig, "{\"depth\":2}");
    std::vector<float> a(16, 1.0f), c(3, 2.0f);
    std::vector<uint8_t> big(64 * 32, 7);
    w.add_copy({"a", DType::F32, {4, 4}}, a.data(), 64);
    w.add_copy({kBig, DType::S8, {64, 32}}, big.data(), big.size());
    w.add_copy({"c", DType::F32, {3}}, c.data(), 12);
    w.write(path_);
    std::ifstream f(path_, std::ios::binary);
    orig_.b.assign(std::istreambuf_iterator<char>(f), {});
    ASSERT_GT(orig_.b.size(), 4096u);
    Blob ok(path_, BlobOpenOptions{true, false});  // the original is fine
  }
  void TearDown() override { ::unlink(path_.c_str()); }

  // Writes `x` and returns the reader's error ("(no error)" if it opened).
  std::string open_error(const Bytes& x, bool verify = false) {
    FILE* f = std::fopen(path_.c_str(), "wb");
    if (!x.b.empty()) std::fwrite(x.b.data(), 1, x.b.size(), f);
    std::fclose(f);
    try {
      Blob b(path_, BlobOpenOptions{verify, false});
    } catch (const Error& e) {
      return e.what();
    } catch (const std::exception& e) {
      return std::string("non-ffvo exception: ") + e.what();
    }
    return "(no error)";
  }
  Bytes truncated(size_t n) const {
    Bytes x = orig_;
    x.b.resize(n);
    return x;
  }
  std::string p() const { return path_ + ": "; }

  std::string path_;
  Bytes orig_;
};

}  // namespace

TEST_F(BlobDamage, WrongMagic) {
  Bytes x = orig_;
  std::memcpy(x.b.data(), "FFVOBLOX", 8);
  EXPECT_EQ(open_error(x), p() + "not an FFVO blob (magic 'FFVOBLOX', expected 'FFVOBLOB')");
}

TEST_F(BlobDamage, NewerVersion) {
  Bytes x = orig_;
  x.set32(8, 7);
  x.fix();
  EXPECT_EQ(open_error(x), p() + "format version 7 is newer than this build (1); rebuild ffvo or "
                                 "convert the model again");
}

TEST_F(BlobDamage, TruncatedInHeader) {
  EXPECT_EQ(open_error(truncated(60)),
            p() + "truncated: the header needs 128 bytes but the file has 60");
  EXPECT_EQ(open_error(truncated(12)),
            p() + "truncated: the header needs 128 bytes but the file has 12");
}

TEST_F(BlobDamage, TruncatedInDirectory) {
  EXPECT_EQ(open_error(truncated(200)),
            p() + "truncated: tensor directory ends at 512 but the file has 200 bytes");
}

TEST_F(BlobDamage, TruncatedInStringTable) {
  size_t s = size_t(orig_.get64(64));
  EXPECT_EQ(open_error(truncated(s + 3)),
            p() + "truncated: string table ends at " + std::to_string(s + orig_.get64(72)) +
                " but the file has " + std::to_string(s + 3) + " bytes");
}

TEST_F(BlobDamage, TruncatedInData) {
  size_t off = size_t(orig_.get64(orig_.entry(1) + 64));
  size_t cut = off + 1000;
  EXPECT_EQ(open_error(truncated(cut)),
            p() + "truncated: tensor '" + kBig + "' data ends at " + std::to_string(off + 2048) +
                " but the file has " + std::to_string(cut) + " bytes");
  // Cut exactly at the end of the last tensor's predecessor.
  size_t c_off = size_t(orig_.get64(orig_.entry(2) + 64));
  EXPECT_EQ(open_error(truncated(c_off)),
            p() + "truncated: tensor 'c' data ends at " + std::to_string(c_off + 12) +
                " but the file has " + std::to_string(c_off) + " bytes");
}

TEST_F(BlobDamage, TrailingBytes) {
  Bytes x = orig_;
  x.b.push_back(0);
  EXPECT_EQ(open_error(x), p() + "the file has " + std::to_string(x.b.size()) +
                               " bytes but the header says " + std::to_string(orig_.b.size()) +
                               " (trailing data)");
}

TEST_F(BlobDamage, OffsetOverflow) {
  Bytes x = orig_;
  x.set64(x.entry(1) + 64, UINT64_MAX - 100);
  x.fix();
  EXPECT_EQ(open_error(x), p() + "tensor '" + kBig + "': data offset " +
                               std::to_string(UINT64_MAX - 100) + " + size 2048 overflows");
  Bytes y = orig_;
  y.set64(32, UINT64_MAX - 8);  // KV block offset
  y.fix();
  EXPECT_EQ(open_error(y), p() + "KV block offset " + std::to_string(UINT64_MAX - 8) +
                               " + size 32 overflows");
  Bytes z = orig_;
  z.set64(z.entry(0) + 32, uint64_t(1) << 40);  // dims product overflows with dims[1]
  z.set64(z.entry(0) + 40, uint64_t(1) << 40);
  z.fix();
  EXPECT_EQ(open_error(z), p() + "tensor 'a': element count of shape [1099511627776, "
                                 "1099511627776] overflows");
}

TEST_F(BlobDamage, SizeMismatchWithDims) {
  Bytes x = orig_;
  x.set64(x.entry(1) + 32, 65);  // dims[0] 64 -> 65
  x.fix();
  EXPECT_EQ(open_error(x), p() + "tensor '" + kBig + "' size mismatch: shape [65, 32] of s8 "
                                 "needs 2080 bytes but the entry says 2048");
}

TEST_F(BlobDamage, MisalignedOffset) {
  Bytes x = orig_;
  uint64_t off = x.get64(x.entry(0) + 64);
  x.set64(x.entry(0) + 64, off + 4);
  x.fix();
  EXPECT_EQ(open_error(x),
            p() + "tensor 'a' data offset " + std::to_string(off + 4) + " is not aligned to 64");
  // A tensor of 1 MiB or more must start on a 4 KiB page, 64 B is not enough for it.
  Bytes y = orig_;
  y.set64(y.entry(1) + 72, 1u << 20);
  y.set64(y.entry(1) + 32, 1u << 15);  // dims [32768, 32] of s8 = 1 MiB
  y.fix();
  EXPECT_EQ(open_error(y), p() + "tensor '" + kBig + "' data offset " +
                               std::to_string(y.get64(y.entry(1) + 64)) + " is not aligned to 4096");
}

TEST_F(BlobDamage, DuplicateName) {
  Bytes x = orig_;
  // Entry 2 ("c") points its name at entry 0's ("a").
  x.set64(x.entry(2), x.get64(x.entry(0)));
  x.set32(x.entry(2) + 8, le32(x, x.entry(0) + 8));
  x.fix();
  EXPECT_EQ(open_error(x), p() + "duplicate tensor name 'a' (entries 0 and 2)");
}

TEST_F(BlobDamage, OverlappingTensors) {
  Bytes x = orig_;
  uint64_t a_off = x.get64(x.entry(0) + 64);
  x.set64(x.entry(2) + 64, a_off);  // 'c' (12 bytes) inside 'a' (64 bytes)
  x.fix();
  std::string a = std::to_string(a_off);
  EXPECT_EQ(open_error(x), p() + "tensors 'a' [" + a + ", " + std::to_string(a_off + 64) +
                               ") and 'c' [" + a + ", " + std::to_string(a_off + 12) + ") overlap");
}

TEST_F(BlobDamage, BadHeaderChecksum) {
  Bytes x = orig_;
  x.b[20] ^= 1;  // alignment field, checksum left stale
  std::string e = open_error(x);
  EXPECT_NE(e.find(p() + "header checksum mismatch (stored 0x"), std::string::npos) << e;
  EXPECT_NE(e.find("the header is damaged"), std::string::npos) << e;
}

TEST_F(BlobDamage, BadMetadataChecksum) {
  Bytes x = orig_;
  x.b[size_t(x.get64(64))] ^= 0x20;  // first byte of the string table: a name
  std::string e = open_error(x);
  EXPECT_NE(e.find(p() + "metadata checksum mismatch"), std::string::npos) << e;
}

TEST_F(BlobDamage, BadTensorCrc) {
  Bytes x = orig_;
  x.b[size_t(x.get64(x.entry(1) + 64)) + 100] ^= 1;
  EXPECT_EQ(open_error(x, false), "(no error)");  // lazy: not checked at open
  std::string e = open_error(x, true);
  EXPECT_EQ(e.rfind(p() + "tensor '" + kBig + "' is corrupt: crc32c 0x", 0), 0u) << e;
}

TEST_F(BlobDamage, ParallelVerifyNamesTheFirstCorruptTensor) {
  Bytes x = orig_;
  x.b[size_t(x.get64(x.entry(2) + 64))] ^= 1;      // 'c'
  x.b[size_t(x.get64(x.entry(1) + 64)) + 5] ^= 1;  // and the big one before it
  open_error(x);  // writes the file
  Blob b(path_);
  ThreadPool pool(3);
  std::string e;
  try {
    b.verify_all(&pool);
  } catch (const Error& err) {
    e = err.what();
  }
  EXPECT_EQ(e.rfind(p() + "tensor '" + kBig + "' is corrupt", 0), 0u) << e;
  b.verify(b.get("a"));  // the intact one passes (and is remembered)
  EXPECT_THROW(b.verify(b.get("c")), Error);
}

TEST_F(BlobDamage, NameOutsideStringTable) {
  Bytes x = orig_;
  x.set64(x.entry(1), 1u << 30);
  x.fix();
  EXPECT_EQ(open_error(x), p() + "tensor 1 name (offset 1073741824, length 25) lies outside the "
                                 "string table (" + std::to_string(x.get64(72)) + " bytes)");
}

TEST_F(BlobDamage, UnknownDtypeAndTooManyDims) {
  Bytes x = orig_;
  x.b[x.entry(0) + 12] = 42;
  x.fix();
  EXPECT_EQ(open_error(x), p() + "tensor 'a' has unknown dtype code 42");
  Bytes y = orig_;
  y.b[y.entry(0) + 13] = 5;
  y.fix();
  EXPECT_EQ(open_error(y), p() + "tensor 'a' has 5 dimensions (at most 4)");
}

TEST_F(BlobDamage, TensorOutsideDataSection) {
  Bytes x = orig_;
  x.set64(x.entry(0) + 64, 0);  // into the header
  x.fix();
  std::string e = open_error(x);
  EXPECT_NE(e.find(p() + "tensor 'a' data [0, 64) lies outside the data section"),
            std::string::npos) << e;
}

TEST_F(BlobDamage, DirectoryCountMismatch) {
  Bytes x = orig_;
  x.set32(28, 4);  // n_tensors 3 -> 4 with the old directory size
  x.fix();
  EXPECT_EQ(open_error(x), p() + "tensor directory size 384 does not match 4 entries of 128 bytes");
}

// Every single-byte change to the header, directory and KV block (checksums fixed, so the
// parser sees it) must give an ffvo::Error or a valid blob - never a crash or another exception.
TEST_F(BlobDamage, NoByteChangeCrashes) {
  size_t meta_end = size_t(orig_.get64(64) + orig_.get64(72));
  int errors = 0, opened = 0;
  for (size_t i = 0; i < meta_end; ++i) {
    if (i >= 104 && i < 108) continue;  // the metadata checksum itself (fix() rewrites it)
    if (i >= 124 && i < 128) continue;  // the header checksum itself
    for (uint8_t v : {uint8_t(0xff), uint8_t(orig_.b[i] ^ 0x80), uint8_t(orig_.b[i] + 1)}) {
      if (v == orig_.b[i]) continue;
      Bytes x = orig_;
      x.b[i] = v;
      x.fix();
      std::string e = open_error(x);
      ASSERT_EQ(e.find("non-ffvo exception"), std::string::npos) << "byte " << i << ": " << e;
      if (e == "(no error)") {
        ++opened;
      } else {
        ASSERT_EQ(e.rfind(p(), 0), 0u) << "byte " << i << ": " << e;
        ++errors;
      }
    }
  }
  std::printf("byte sweep: %d refused, %d still valid (e.g. a changed name character)\n", errors,
              opened);
  EXPECT_GT(errors, 800);
}

TEST_F(BlobDamage, NoTruncationCrashes) {
  for (size_t n = 0; n < orig_.b.size(); n += (n < 1024 ? 1 : 97)) {
    std::string e = open_error(truncated(n));
    ASSERT_EQ(e.rfind(p(), 0), 0u) << "length " << n << ": " << e;
  }
}
