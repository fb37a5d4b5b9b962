// JPEG frames that are damaged are errors naming the file, not frames with invented pixels:
// libjpeg turns a stream that ends early or corrupt data into a warning and goes on decoding
// grey, so image_io makes its warnings errors; and a header declaring a huge image over a few
// bytes of data fails at the first missing row without first allocating and zero-filling it.
#include <stdio.h>
// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>

#include <chrono>
#include <fstream>
#include <string>
#include <vector>

#include "ffvo/model/image_io.h"
#include "ffvo/runtime/error.h"
#include "model_test_util.h"

namespace ffvo::model {
namespace {

using testing_util::temp_path;

std::string encode_jpeg(int w, int h) {
  std::vector<unsigned char> rgb(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) rgb[(size_t(y) * w + x) * 3 + c] = (unsigned char)((x * 7 + y * 13 + c * 50) & 255);
  jpeg_compress_struct cinfo;
  jpeg_error_mgr jerr;
  cinfo.err = jpeg_std_error(&jerr);
  jpeg_create_compress(&cinfo);
  unsigned char* buf = nullptr;
  unsigned long size = 0;
  jpeg_mem_dest(&cinfo, &buf, &size);
  cinfo.image_width = JDIMENSION(w);
  cinfo.image_height = JDIMENSION(h);
  cinfo.input_components = 3;
  cinfo.in_color_space = JCS_RGB;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, 90, TRUE);
  jpeg_start_compress(&cinfo, TRUE);
  while (cinfo.next_scanline < cinfo.image_height) {
    JSAMPROW row = rgb.data() + size_t(cinfo.next_scanline) * w * 3;
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  std::string out(reinterpret_cast<char*>(buf), size);
  jpeg_destroy_compress(&cinfo);
  free(buf);
  return out;
}

void expect_refused(const std::string& path) {
  try {
    read_image(path);
    FAIL() << "accepted " << path;
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find("JPEG"), std::string::npos) << m;
  }
}

TEST(JpegInput, WholeFileDecodesAndDamagedOnesAreErrors) {
  const std::string jpg = encode_jpeg(96, 40);
  const std::string good = temp_path("good.jpg"), cut = temp_path("cut.jpg"), bad = temp_path("bad.jpg");
  { std::ofstream(good, std::ios::binary) << jpg; }
  RgbImage img = read_image(good);
  EXPECT_EQ(img.width, 96);
  EXPECT_EQ(img.height, 40);
  ASSERT_EQ(img.rgb.size(), size_t(96 * 40 * 3));
  // Half the file: libjpeg would warn "premature end" and return grey rows.
  { std::ofstream(cut, std::ios::binary) << jpg.substr(0, jpg.size() / 2); }
  expect_refused(cut);
  // Entropy data overwritten with a marker-like byte pattern.
  std::string damaged = jpg;
  for (size_t i = damaged.size() / 2; i < damaged.size() / 2 + 40; ++i) damaged[i] = char(0xFF);
  { std::ofstream(bad, std::ios::binary) << damaged; }
  expect_refused(bad);
}

TEST(JpegInput, HugeDeclaredSizeOverFewBytesFailsFast) {
  // 150 bytes declaring 10030 x 13840 pixels (found by fuzz_image); before, it decoded 139 Mpx
  // of padding in seconds and became a frame.
  const std::string path = std::string(FFVO_TEST_DATA) + "/../../fuzz/known_slow/jpeg_150_bytes_slow_decode.jpg";
  const auto t0 = std::chrono::steady_clock::now();
  expect_refused(path);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(s, 2.0) << "took " << s << " s";  // generous: ASan builds and a loaded host
}

}  // namespace
}  // namespace ffvo::model
