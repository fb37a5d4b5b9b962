// The product's one PNG module (ffvo/model/image_io.h): every layout it writes reads back as
// written, at both compression settings; 16-bit samples keep their full value and byte order;
// wrong layouts, wrong sizes and unwritable paths are errors naming the file.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "ffvo/model/font5x7.h"
#include "ffvo/model/image_io.h"
#include "ffvo/runtime/error.h"
#include "model_test_util.h"

namespace ffvo::model {
namespace {

using namespace testing_util;

std::string bytes_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The exception's message for f(), or "" when it does not throw ffvo::Error.
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ImageIoWrite, Rgb8AndGrey8ReadBackAtBothCompressions) {
  const int w = 37, h = 11;  // odd sizes: no row padding to hide behind
  std::vector<uint8_t> rgb(size_t(w) * h * 3), grey(size_t(w) * h);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = uint8_t(i * 31 + (i >> 5));
  for (size_t i = 0; i < grey.size(); ++i) grey[i] = uint8_t(255 - i * 13);
  for (PngCompression c : {PngCompression::Small, PngCompression::Fast}) {
    const std::string tag = c == PngCompression::Fast ? "fast" : "small";
    const std::string pc = temp_path("rgb8_" + tag + ".png"), pg = temp_path("grey8_" + tag + ".png");
    write_png_rgb8(pc, w, h, rgb.data(), c);
    write_png_grey8(pg, w, h, grey.data(), c);
    RgbImage a = read_png(pc);
    ASSERT_EQ(a.width, w);
    ASSERT_EQ(a.height, h);
    EXPECT_EQ(a.rgb, rgb) << tag;
    RgbImage g = read_image(pg);  // grey comes back replicated to RGB
    ASSERT_EQ(g.rgb.size(), grey.size() * 3);
    for (size_t i = 0; i < grey.size(); ++i) {
      ASSERT_EQ(g.rgb[3 * i], grey[i]) << tag << " pixel " << i;
      ASSERT_EQ(g.rgb[3 * i + 2], grey[i]) << tag << " pixel " << i;
    }
    // Deterministic: the same pixels give the same bytes.
    const std::string again = temp_path("rgb8_" + tag + "_again.png");
    write_png_rgb8(again, w, h, rgb.data(), c);
    EXPECT_EQ(bytes_of(again), bytes_of(pc)) << tag;
  }
  // The RgbImage overload writes the same file as the pointer one.
  RgbImage img;
  img.width = w;
  img.height = h;
  img.rgb = rgb;
  const std::string p = temp_path("rgb8_image.png");
  write_png(p, img);
  EXPECT_EQ(bytes_of(p), bytes_of(temp_path("rgb8_small.png")));
}

TEST(ImageIoWrite, Grey16KeepsEverySampleAndIsBigEndianOnDisk) {
  const int w = 5, h = 3;
  std::vector<uint16_t> d = {0, 1, 255, 256, 257, 0x1234, 0xFF00, 0x00FF, 40000, 65535,
                             12345, 2, 3, 4, 5};
  for (PngCompression c : {PngCompression::Small, PngCompression::Fast}) {
    const std::string p = temp_path(c == PngCompression::Fast ? "g16_fast.png" : "g16_small.png");
    write_png_grey16(p, w, h, d.data(), c);
    const std::string b = bytes_of(p);
    ASSERT_GE(b.size(), 26u);
    EXPECT_EQ(uint8_t(b[24]), 16) << "IHDR bit depth";
    EXPECT_EQ(uint8_t(b[25]), 0) << "IHDR colour type: grey";
    Grey16Image r = read_png_grey16(p);
    EXPECT_EQ(r.width, w);
    EXPECT_EQ(r.height, h);
    EXPECT_EQ(r.samples, d);
    // The 8-bit reader keeps the high byte (PIL's convert("RGB")): big-endian storage shows.
    RgbImage hi = read_image(p);
    EXPECT_EQ(hi.rgb[3 * 5], 0x12);
    EXPECT_EQ(hi.rgb[3 * 6], 0xFF);
  }
}

TEST(ImageIoErrors, WrongLayoutsAndFilesNameTheFile) {
  const std::string g8 = temp_path("not16.png");
  std::vector<uint8_t> grey(12, 7);
  write_png_grey8(g8, 4, 3, grey.data());
  std::string e = error_of([&] { read_png_grey16(g8); });
  EXPECT_NE(e.find(g8), std::string::npos) << e;
  EXPECT_NE(e.find("16-bit"), std::string::npos) << e;

  const std::string txt = temp_path("not_an_image.png");
  { std::ofstream(txt) << "hello, not a PNG"; }
  e = error_of([&] { read_png(txt); });
  EXPECT_NE(e.find(txt), std::string::npos) << e;
  e = error_of([&] { read_png_grey16(txt); });
  EXPECT_NE(e.find(txt), std::string::npos) << e;
  const std::string missing = temp_path("missing.png");
  e = error_of([&] { read_png(missing); });
  EXPECT_NE(e.find(missing), std::string::npos) << e;
}

TEST(ImageIoErrors, BadSizesAndUnwritablePathsAreRefusedAndLeaveNoFile) {
  const std::string p = temp_path("refused.png");
  std::vector<uint8_t> px(12, 1);
  std::string e = error_of([&] { write_png_rgb8(p, 0, 4, px.data()); });
  EXPECT_NE(e.find(p), std::string::npos) << e;
  e = error_of([&] { write_png_grey8(p, 4, 3, nullptr); });
  EXPECT_NE(e.find(p), std::string::npos) << e;
  RgbImage wrong;
  wrong.width = 4;
  wrong.height = 4;
  wrong.rgb.resize(10);  // not 4 * 4 * 3
  e = error_of([&] { write_png(p, wrong); });
  EXPECT_NE(e.find(p), std::string::npos) << e;
  EXPECT_NE(::access(p.c_str(), F_OK), 0) << "a refused write left a file";

  const std::string nodir = temp_path("no_such_dir") + "/x.png";
  e = error_of([&] { write_png_grey8(nodir, 4, 3, px.data()); });
  EXPECT_NE(e.find(nodir), std::string::npos) << e;
}

TEST(Font5x7, HasTheLabelCharactersAndFallsBackToUpperCase) {
  for (char c : std::string("0123456789.,:-+=/%()mkx ABCXYZ"))
    EXPECT_NE(glyph5x7(c), nullptr) << "'" << c << "'";
  EXPECT_EQ(glyph5x7('a'), glyph5x7('A'));
  EXPECT_NE(glyph5x7('m'), glyph5x7('M')) << "'m' has its own glyph (unit labels)";
  EXPECT_EQ(glyph5x7('\x01'), nullptr);
  // Every row fits the 5 columns.
  for (char c : std::string("0123456789mk.")) {
    const uint8_t* g = glyph5x7(c);
    for (int r = 0; r < kGlyphHeight; ++r) EXPECT_EQ(g[r] >> kGlyphWidth, 0) << c;
  }
}

}  // namespace
}  // namespace ffvo::model
