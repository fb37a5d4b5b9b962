// Pre-processing: pi3's size rules (spec/pi3.md 2.3 worked examples), image decoding
// conversions, LANCZOS resize wrapper, float conversion.
#include <png.h>
#include <stdio.h>
#include <jpeglib.h>
#include <unistd.h>

#include <cstring>

#include "model_test_util.h"
#include "ffvo/runtime/error.h"

namespace ffvo::model {
namespace {

using namespace testing_util;

TEST(SizeRule, PixelBudgetWorkedExamples) {
  EXPECT_EQ(size_pixel_budget(1241, 376), (Size2{924, 266}));
  EXPECT_EQ(size_pixel_budget(1216, 352), (Size2{938, 266}));
  EXPECT_EQ(size_pixel_budget(640, 480), (Size2{574, 434}));
  EXPECT_EQ(size_pixel_budget(1920, 1080), (Size2{672, 378}));
  // Small images are scaled up to the budget too.
  Size2 s = size_pixel_budget(64, 48);
  EXPECT_EQ(s, (Size2{574, 434}));
}

TEST(SizeRule, Width518WorkedExamples) {
  EXPECT_EQ(size_fixed_width(1241, 376), (Size2{518, 154}));
  EXPECT_EQ(size_fixed_width(1216, 352), (Size2{518, 154}));
  EXPECT_EQ(size_fixed_width(640, 480), (Size2{518, 392}));
  EXPECT_EQ(size_fixed_width(1920, 1080), (Size2{518, 294}));
  EXPECT_EQ(size_fixed_width(1241, 376, 512), (Size2{504, 154}));  // 512 -> 504 on the 14-grid
  SizeRule r;
  EXPECT_TRUE(parse_size_rule("518", &r));
  EXPECT_EQ(r, SizeRule::Width518);
  EXPECT_TRUE(parse_size_rule("pixels", &r));
  EXPECT_FALSE(parse_size_rule("bogus", &r));
}

// Writes a PNG with libpng's low-level API in any color type / depth.
void write_raw_png(const std::string& path, int w, int h, int color, int depth,
                   const std::vector<uint8_t>& rows, const std::vector<png_color>& palette = {}) {
  FILE* f = fopen(path.c_str(), "wb");
  ASSERT_TRUE(f);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, f);
  png_set_IHDR(png, info, w, h, depth, color, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (!palette.empty()) png_set_PLTE(png, info, palette.data(), int(palette.size()));
  png_write_info(png, info);
  size_t stride = rows.size() / size_t(h);
  for (int y = 0; y < h; ++y) png_write_row(png, const_cast<uint8_t*>(rows.data() + y * stride));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  fclose(f);
}

TEST(ImageIo, PngConversionsAsPilConvertRgb) {
  // grey 8-bit -> replicated
  std::string p = temp_path("grey.png");
  write_raw_png(p, 2, 1, PNG_COLOR_TYPE_GRAY, 8, {10, 200});
  RgbImage g = read_image(p);
  EXPECT_EQ(g.rgb, (std::vector<uint8_t>{10, 10, 10, 200, 200, 200}));
  // 16-bit RGB -> high byte
  p = temp_path("rgb16.png");
  write_raw_png(p, 1, 1, PNG_COLOR_TYPE_RGB, 16, {0x12, 0x34, 0xAB, 0xFF, 0x00, 0x80});
  EXPECT_EQ(read_image(p).rgb, (std::vector<uint8_t>{0x12, 0xAB, 0x00}));
  // palette
  p = temp_path("pal.png");
  write_raw_png(p, 2, 1, PNG_COLOR_TYPE_PALETTE, 8, {1, 0}, {{1, 2, 3}, {40, 50, 60}});
  EXPECT_EQ(read_image(p).rgb, (std::vector<uint8_t>{40, 50, 60, 1, 2, 3}));
  // RGBA: alpha dropped, colour kept (no compositing)
  p = temp_path("rgba.png");
  write_raw_png(p, 1, 1, PNG_COLOR_TYPE_RGB_ALPHA, 8, {90, 80, 70, 0});
  EXPECT_EQ(read_image(p).rgb, (std::vector<uint8_t>{90, 80, 70}));
  // grey + alpha, 16-bit
  p = temp_path("ga16.png");
  write_raw_png(p, 1, 1, PNG_COLOR_TYPE_GRAY_ALPHA, 16, {0x77, 0x01, 0x00, 0x00});
  EXPECT_EQ(read_image(p).rgb, (std::vector<uint8_t>{0x77, 0x77, 0x77}));
}

TEST(ImageIo, GreyJpegBecomesThreeChannels) {
  std::string p = temp_path("grey.jpg");
  FILE* f = fopen(p.c_str(), "wb");
  ASSERT_TRUE(f);
  jpeg_compress_struct c;
  jpeg_error_mgr err;
  c.err = jpeg_std_error(&err);
  jpeg_create_compress(&c);
  jpeg_stdio_dest(&c, f);
  c.image_width = 16;
  c.image_height = 8;
  c.input_components = 1;
  c.in_color_space = JCS_GRAYSCALE;
  jpeg_set_defaults(&c);
  jpeg_set_quality(&c, 100, TRUE);
  jpeg_start_compress(&c, TRUE);
  std::vector<uint8_t> row(16, 128);
  while (c.next_scanline < c.image_height) {
    JSAMPROW r = row.data();
    jpeg_write_scanlines(&c, &r, 1);
  }
  jpeg_finish_compress(&c);
  jpeg_destroy_compress(&c);
  fclose(f);
  RgbImage img = read_image(p);
  ASSERT_EQ(img.width, 16);
  ASSERT_EQ(img.height, 8);
  for (size_t i = 0; i < img.rgb.size(); ++i) EXPECT_NEAR(int(img.rgb[i]), 128, 1);
}

TEST(ImageIo, TruncatedFilesAreRefusedWithTheirName) {
  std::string good = temp_path("trunc_src.png");
  RgbImage img;
  img.width = 20;
  img.height = 20;
  img.rgb.resize(20 * 20 * 3);
  for (size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = uint8_t(i * 7);
  write_png(good, img);
  FILE* f = fopen(good.c_str(), "rb");
  std::vector<char> bytes(4096);
  size_t n = fread(bytes.data(), 1, bytes.size(), f);
  fclose(f);
  std::string cut = temp_path("trunc.png");
  f = fopen(cut.c_str(), "wb");
  fwrite(bytes.data(), 1, n / 2, f);
  fclose(f);
  try {
    read_image(cut);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(cut), std::string::npos) << e.what();
  }
}

TEST(Preprocess, LanczosKeepsConstantImagesAndToChwScales) {
  RgbImage img;
  img.width = 41;
  img.height = 13;
  img.rgb.assign(size_t(41 * 13 * 3), 0);
  for (size_t i = 0; i < img.rgb.size(); i += 3) {
    img.rgb[i] = 10;
    img.rgb[i + 1] = 128;
    img.rgb[i + 2] = 250;
  }
  RgbImage r = resize_lanczos(img, {28, 14});
  ASSERT_EQ(r.rgb.size(), size_t(28 * 14 * 3));
  for (size_t i = 0; i < r.rgb.size(); i += 3) {
    EXPECT_EQ(r.rgb[i], 10);
    EXPECT_EQ(r.rgb[i + 1], 128);
    EXPECT_EQ(r.rgb[i + 2], 250);
  }
  std::vector<float> chw;
  to_chw_float(r, &chw);
  ASSERT_EQ(chw.size(), size_t(3 * 28 * 14));
  EXPECT_FLOAT_EQ(chw[0], 10.0f / 255.0f);
  EXPECT_FLOAT_EQ(chw[28 * 14], 128.0f / 255.0f);
  EXPECT_FLOAT_EQ(chw[2 * 28 * 14 + 5], 250.0f / 255.0f);
}

}  // namespace
}  // namespace ffvo::model
