// PNG encoding (model/include/ffvo/model/image_io.h): one libpng writer for 8-bit RGB, 8-bit grey
// and 16-bit grey, streamed into an ffvo::AtomicFile so that a failed or interrupted write
// leaves no partial file under the final name.
#include <png.h>

#include <csetjmp>
#include <exception>
#include <string>
#include <vector>

#include "ffvo/model/image_io.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"

namespace ffvo::model {
namespace {

struct WriteState {
  AtomicFile* file;
  std::string error;  // an exception cannot cross libpng's C frames
};

void write_cb(png_structp png, png_bytep data, png_size_t n) {
  auto* st = static_cast<WriteState*>(png_get_io_ptr(png));
  try {
    st->file->write(data, n);
  } catch (const std::exception& e) {
    st->error = e.what();
    png_error(png, "write failed");
  }
}
void flush_cb(png_structp) {}

// libpng's own messages (a bad IHDR, say) are kept for the exception, not printed.
void error_cb(png_structp png, png_const_charp msg) {
  auto* st = static_cast<WriteState*>(png_get_error_ptr(png));
  if (st->error.empty()) st->error = msg;
  png_longjmp(png, 1);
}
void warning_cb(png_structp, png_const_charp) {}

void check_args(const std::string& path, int width, int height, const void* data) {
  // PNG allows 2^31 - 1 a side; this bound keeps width * height * 6 far from overflow.
  if (width < 1 || height < 1 || width > (1 << 20) || height > (1 << 20) || !data)
    throw file_error(path, "refusing to write a PNG of " + std::to_string(width) + "x" +
                               std::to_string(height) + " pixels" + (data ? "" : " with no data"));
}

// rows: `height` pointers to `width * channels` samples of `bit_depth` bits, big-endian for 16.
void encode(const std::string& path, int width, int height, int color_type, int bit_depth,
            const std::vector<png_bytep>& rows, PngCompression c) {
  AtomicFile file(path);
  WriteState st{&file, {}};
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &st, error_cb, warning_cb);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw file_error(path, "libpng could not start");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw file_error(path, "PNG write failed" + (st.error.empty() ? "" : ": " + st.error));
  }
  png_set_write_fn(png, &st, write_cb, flush_cb);
  if (c == PngCompression::Fast) {
    png_set_compression_level(png, 2);
    png_set_filter(png, 0, PNG_FILTER_SUB);
  } else {
    png_set_compression_level(png, 6);  // libpng's adaptive filters
  }
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), bit_depth, color_type,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, const_cast<png_bytepp>(rows.data()));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  file.commit();
}

std::vector<png_bytep> row_pointers(const uint8_t* data, int width, int height, size_t bytes_per_px) {
  std::vector<png_bytep> rows(static_cast<size_t>(height));
  for (int y = 0; y < height; ++y)
    rows[size_t(y)] = const_cast<png_bytep>(data + size_t(y) * size_t(width) * bytes_per_px);
  return rows;
}

}  // namespace

void write_png_rgb8(const std::string& path, int width, int height, const uint8_t* rgb,
                    PngCompression c) {
  check_args(path, width, height, rgb);
  encode(path, width, height, PNG_COLOR_TYPE_RGB, 8, row_pointers(rgb, width, height, 3), c);
}

void write_png_grey8(const std::string& path, int width, int height, const uint8_t* grey,
                     PngCompression c) {
  check_args(path, width, height, grey);
  encode(path, width, height, PNG_COLOR_TYPE_GRAY, 8, row_pointers(grey, width, height, 1), c);
}

void write_png_grey16(const std::string& path, int width, int height, const uint16_t* grey,
                      PngCompression c) {
  check_args(path, width, height, grey);
  const size_t n = size_t(width) * size_t(height);
  std::vector<uint8_t> be(n * 2);
  for (size_t i = 0; i < n; ++i) {
    be[2 * i] = uint8_t(grey[i] >> 8);
    be[2 * i + 1] = uint8_t(grey[i] & 0xff);
  }
  encode(path, width, height, PNG_COLOR_TYPE_GRAY, 16, row_pointers(be.data(), width, height, 2), c);
}

void write_png(const std::string& path, const RgbImage& img, PngCompression c) {
  if (img.width <= 0 || img.height <= 0 || img.rgb.size() != size_t(img.width) * img.height * 3)
    throw file_error(path, "refusing to write an image with no pixels or a wrong buffer size");
  write_png_rgb8(path, img.width, img.height, img.rgb.data(), c);
}

}  // namespace ffvo::model
