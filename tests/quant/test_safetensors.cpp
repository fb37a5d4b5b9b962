// safetensors reading, with small files written by the test itself: F32 / F16 / BF16 data,
// metadata, and malformed headers that each give a clear error naming file and tensor.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <unistd.h>

#include "ffvo/quant/safetensors.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/half.h"

using namespace ffvo;
using namespace ffvo::quant;

namespace {

std::string tmp_path(const std::string& name) {
  return std::string(::testing::TempDir()) + "ffvo_st_" + std::to_string(::getpid()) + "_" + name;
}

// Writes [u64 len][header][data]; `header_len_override` lies about the length.
std::string write_st(const std::string& name, const std::string& header,
                     const std::vector<uint8_t>& data, int64_t header_len_override = -1) {
  std::string p = tmp_path(name);
  FILE* f = std::fopen(p.c_str(), "wb");
  uint64_t n = header_len_override >= 0 ? uint64_t(header_len_override) : header.size();
  uint8_t len[8];
  for (int i = 0; i < 8; ++i) len[i] = uint8_t(n >> (8 * i));
  std::fwrite(len, 1, 8, f);
  std::fwrite(header.data(), 1, header.size(), f);
  if (!data.empty()) std::fwrite(data.data(), 1, data.size(), f);
  std::fclose(f);
  return p;
}

std::string open_error(const std::string& p, bool allow = false) {
  try {
    SafetensorsFile f(p, allow);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

template <class T>
void append(std::vector<uint8_t>& v, const T* p, size_t n) {
  const uint8_t* b = reinterpret_cast<const uint8_t*>(p);
  v.insert(v.end(), b, b + n * sizeof(T));
}

}  // namespace

TEST(Safetensors, ReadsF32F16Bf16) {
  const float f32[6] = {1.0f, -2.5f, 3.14159f, 0.0f, 1e-3f, -7.0f};
  uint16_t f16[3], bf16[4];
  const float f16_src[3] = {0.5f, -1.25f, 65504.0f};
  const float bf16_src[4] = {1.0f, -3.0f, 3.140625f, 1e30f};
  for (int i = 0; i < 3; ++i) f16[i] = f32_to_f16(f16_src[i]);
  for (int i = 0; i < 4; ++i) bf16[i] = f32_to_bf16(bf16_src[i]);
  std::vector<uint8_t> data;
  append(data, f32, 6);   // [0, 24)
  append(data, f16, 3);   // [24, 30)
  append(data, bf16, 4);  // [30, 38): misaligned for f32 reads, which must still work
  std::string header =
      R"({"__metadata__": {"format": "pt", "note": "x"},
          "w": {"dtype": "F32", "shape": [2, 3], "data_offsets": [0, 24]},
          "h": {"dtype": "F16", "shape": [3], "data_offsets": [24, 30]},
          "b": {"dtype": "BF16", "shape": [2, 1, 2], "data_offsets": [30, 38]},
          "empty": {"dtype": "F32", "shape": [0, 5], "data_offsets": [38, 38]}})";
  std::string p = write_st("ok.safetensors", header, data);
  SafetensorsFile f(p);
  ASSERT_EQ(f.tensors().size(), 4u);
  EXPECT_EQ(f.tensors()[0].name, "w");  // header order
  EXPECT_EQ(f.tensors()[2].name, "b");
  EXPECT_EQ(f.header_size(), header.size());
  ASSERT_EQ(f.metadata().size(), 2u);
  EXPECT_EQ(f.metadata()[0], std::make_pair(std::string("format"), std::string("pt")));
  const SafetensorsTensor& w = f.get("w");
  EXPECT_EQ(w.dtype, DType::F32);
  EXPECT_EQ(w.shape_string(), "[2, 3]");
  EXPECT_EQ(w.offset, 8 + header.size());
  EXPECT_EQ(static_cast<const uint8_t*>(w.data), f.mapping().data() + w.offset);
  EXPECT_EQ(f.read_f32("w"), std::vector<float>(f32, f32 + 6));
  EXPECT_EQ(f.read_f32("h"), std::vector<float>(f16_src, f16_src + 3));
  std::vector<float> b = f.read_f32("b");
  ASSERT_EQ(b.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(b[size_t(i)], bf16_to_f32(bf16[i]));  // exact widening
  EXPECT_EQ(b[0], 1.0f);
  EXPECT_EQ(b[2], 3.140625f);
  EXPECT_TRUE(f.read_f32("empty").empty());
  EXPECT_TRUE(looks_like_safetensors(p));
  std::string e;
  try {
    f.get("encoder.blocks.0.attn.qkv.weight");
  } catch (const Error& x) {
    e = x.what();
  }
  EXPECT_EQ(e, p + ": no tensor 'encoder.blocks.0.attn.qkv.weight'");
  ::unlink(p.c_str());
}

TEST(Safetensors, UnsupportedDtypeIsNamed) {
  std::vector<uint8_t> data(16 + 12, 0);
  std::string header = R"({"w": {"dtype": "F32", "shape": [3], "data_offsets": [16, 28]},
      "step": {"dtype": "I64", "shape": [2], "data_offsets": [0, 16]}})";
  std::string p = write_st("i64.safetensors", header, data);
  EXPECT_EQ(open_error(p), p + ": tensor 'step': has dtype I64, which this build does not read "
                               "(F32, F16 and BF16 are supported)");
  // Listing mode (ffvo inspect) shows it but refuses to read it.
  SafetensorsFile f(p, true);
  ASSERT_NE(f.find("step"), nullptr);
  EXPECT_FALSE(f.get("step").supported);
  EXPECT_EQ(f.get("step").dtype_name, "I64");
  std::string e;
  try {
    f.read_f32("step");
  } catch (const Error& x) {
    e = x.what();
  }
  EXPECT_EQ(e, p + ": tensor 'step' has dtype I64, which cannot be read as f32 (F32, F16 and "
                   "BF16 are supported)");
  EXPECT_EQ(f.read_f32("w").size(), 3u);
  ::unlink(p.c_str());
}

TEST(Safetensors, MalformedHeaders) {
  std::vector<uint8_t> data(24, 0);
  struct Case { const char* name; std::string header; std::string want; };
  const Case cases[] = {
      {"badjson", "{\"w\": {\"dtype\": \"F32\",, }}", ": header: line 1, column 23: expected a string key, got ','"},
      {"notobj", "[1, 2, 3]     ", ": not a safetensors file: the header does not start with '{'"},
      {"range", R"({"w": {"dtype": "F32", "shape": [2, 3], "data_offsets": [0, 48]}})",
       ": tensor 'w': data_offsets [0, 48] run past the end of the data (24 bytes; the file may be truncated)"},
      {"backwards", R"({"w": {"dtype": "F32", "shape": [0], "data_offsets": [8, 4]}})",
       ": tensor 'w': data_offsets [8, 4] end before they begin"},
      {"mismatch", R"({"w": {"dtype": "F32", "shape": [2, 2], "data_offsets": [0, 24]}})",
       ": tensor 'w': shape [2, 2] of F32 needs 16 bytes but data_offsets span 24"},
      {"negshape", R"({"w": {"dtype": "F32", "shape": [-2, 3], "data_offsets": [0, 24]}})",
       ": tensor 'w': shape[0] is negative (-2)"},
      {"noshape", R"({"w": {"dtype": "F32", "data_offsets": [0, 24]}})",
       ": tensor 'w': missing or non-array \"shape\""},
      {"baddtype", R"({"w": {"dtype": "Q7", "shape": [6], "data_offsets": [0, 24]}})",
       ": tensor 'w': unknown dtype 'Q7'"},
      {"offsets3", R"({"w": {"dtype": "F32", "shape": [6], "data_offsets": [0, 12, 24]}})",
       ": tensor 'w': \"data_offsets\" must be an array [begin, end]"},
      {"overlap", R"({"a": {"dtype": "F32", "shape": [4], "data_offsets": [0, 16]},
                      "b": {"dtype": "F32", "shape": [2], "data_offsets": [8, 16]}})",
       ": tensors 'a' and 'b' overlap in the data"},
      {"metadata", R"({"__metadata__": {"n": 3}})", ": __metadata__ 'n' is a number, expected a string"},
      {"dupkey", R"({"w": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]}, "w": {}})",
       ": header: line 1, column 63: duplicate key 'w'"},
      {"overflow", R"({"w": {"dtype": "F32", "shape": [4294967296, 4294967296], "data_offsets": [0, 24]}})",
       ": tensor 'w': element count of the shape overflows"},
  };
  for (const Case& c : cases) {
    std::string p = write_st(std::string(c.name) + ".safetensors", c.header, data);
    EXPECT_EQ(open_error(p), p + c.want) << c.name;
    ::unlink(p.c_str());
  }
}

TEST(Safetensors, HeaderLengthAndTinyFiles) {
  std::string header = R"({"w": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]}})";
  std::string p = write_st("long.safetensors", header, {0, 0, 0, 0}, 1000000);
  EXPECT_EQ(open_error(p), p + ": not a safetensors file, or truncated: header length 1000000 is "
                               "larger than the rest of the file (" +
                               std::to_string(header.size() + 4) + " bytes)");
  ::unlink(p.c_str());
  p = write_st("huge.safetensors", header, {}, int64_t(0x7fffffffffffffffLL));
  EXPECT_NE(open_error(p).find("header length 9223372036854775807 is larger"), std::string::npos);
  ::unlink(p.c_str());
  p = tmp_path("tiny.safetensors");
  FILE* f = std::fopen(p.c_str(), "wb");
  std::fwrite("abc", 1, 3, f);
  std::fclose(f);
  EXPECT_EQ(open_error(p), p + ": not a safetensors file: 3 bytes, too short for the 8-byte header "
                               "length");
  ::unlink(p.c_str());
  EXPECT_EQ(open_error(tmp_path("missing.safetensors")),
            tmp_path("missing.safetensors") + ": cannot open: No such file or directory");
}
