// PNG / JPEG decoding (model/include/ffvo/model/image_io.h): 8-bit RGB with the conversions of
// PIL's .convert("RGB"), and 16-bit grey PNGs as stored. Encoding: image_io_write.cpp.
#include "ffvo/model/image_io.h"

#include <png.h>
#include <stdio.h>
// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>

#include <cerrno>
#include <csetjmp>
#include <cstring>
#include <memory>

#include "ffvo/runtime/error.h"

namespace ffvo::model {
namespace {

struct FileCloser {
  void operator()(FILE* f) const { if (f) fclose(f); }
};
using FilePtr = std::unique_ptr<FILE, FileCloser>;

// Limits keep a corrupt header from requesting gigabytes.
constexpr int64_t kMaxSide = 1 << 15;
constexpr int64_t kMaxPixels = int64_t(1) << 28;

void check_dims(const std::string& path, int64_t w, int64_t h) {
  if (w <= 0 || h <= 0 || w > kMaxSide || h > kMaxSide || w * h > kMaxPixels)
    throw file_error(path, "image size " + std::to_string(w) + "x" + std::to_string(h) +
                               " is invalid or too large");
}

// ---- PNG ----
struct PngErr {
  jmp_buf jmp;
  char msg[256];
};

void png_error_fn(png_structp png, png_const_charp msg) {
  auto* e = static_cast<PngErr*>(png_get_error_ptr(png));
  std::snprintf(e->msg, sizeof(e->msg), "%s", msg);
  longjmp(e->jmp, 1);
}
void png_warning_fn(png_structp, png_const_charp) {}

// What a PNG decodes into: 8-bit RGB (any colour type, converted as PIL does) or one channel of
// 16-bit samples (depth maps: other layouts refused). Exactly one is set.
struct PngTarget {
  RgbImage* rgb = nullptr;
  Grey16Image* grey16 = nullptr;
};

// Decodes into the target (allocated before setjmp, so no C++ object lives across the longjmp).
bool decode_png(FILE* f, PngTarget out, std::vector<png_bytep>* rows, PngErr* err) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, err, png_error_fn,
                                           png_warning_fn);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return false;
  }
  if (setjmp(err->jmp)) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, f);
  png_read_info(png, info);
  png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  int color = png_get_color_type(png, info);
  int depth = png_get_bit_depth(png, info);
  if (w == 0 || h == 0 || w > kMaxSide || h > kMaxSide || int64_t(w) * h > kMaxPixels) {
    std::snprintf(err->msg, sizeof(err->msg), "image size %ux%u is invalid or too large", w, h);
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  size_t px_bytes = 3;
  if (out.rgb) {
    // PIL keeps the high byte of 16-bit samples: strip, not scale.
    if (depth == 16) png_set_strip_16(png);
    if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (color == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (color == PNG_COLOR_TYPE_GRAY || color == PNG_COLOR_TYPE_GRAY_ALPHA)
      png_set_gray_to_rgb(png);
    // Alpha (and a tRNS chunk, which PIL also ignores for RGB conversion) is dropped.
    png_set_strip_alpha(png);
  } else {
    // A depth map read as 8-bit, or a colour image read as depth, would give silently wrong metres.
    if (color != PNG_COLOR_TYPE_GRAY || depth != 16) {
      std::snprintf(err->msg, sizeof(err->msg),
                    "expected one channel of 16-bit samples, found colour type %d at %d bits", color, depth);
      png_destroy_read_struct(&png, &info, nullptr);
      return false;
    }
    const uint16_t probe = 1;
    if (*reinterpret_cast<const uint8_t*>(&probe) == 1) png_set_swap(png);  // PNG is big-endian
    px_bytes = 2;
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != size_t(w) * px_bytes) {
    std::snprintf(err->msg, sizeof(err->msg), "unsupported PNG pixel layout");
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_bytep data;
  if (out.rgb) {
    out.rgb->width = int(w);
    out.rgb->height = int(h);
    out.rgb->rgb.resize(size_t(w) * h * 3);
    data = out.rgb->rgb.data();
  } else {
    out.grey16->width = int(w);
    out.grey16->height = int(h);
    out.grey16->samples.resize(size_t(w) * h);
    data = reinterpret_cast<png_bytep>(out.grey16->samples.data());
  }
  rows->resize(h);
  for (png_uint_32 y = 0; y < h; ++y) (*rows)[y] = data + size_t(y) * w * px_bytes;
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

// ---- JPEG ----
struct JpegErr {
  jpeg_error_mgr mgr;
  jmp_buf jmp;
  char msg[JMSG_LENGTH_MAX];
};

void jpeg_error_exit(j_common_ptr cinfo) {
  auto* e = reinterpret_cast<JpegErr*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, e->msg);
  longjmp(e->jmp, 1);
}
// libjpeg reports damaged data (a stream that ends early, corrupt entropy data, a bad marker)
// as a warning (level -1) and goes on inventing grey pixels; a frame made up that way would reach
// the network as if it were real, so a warning is an error here. Trace messages (level >= 0)
// stay silent.
void jpeg_warning_is_error(j_common_ptr cinfo, int level) {
  if (level < 0) jpeg_error_exit(cinfo);
}

bool decode_jpeg(FILE* f, RgbImage* img, JpegErr* err) {
  jpeg_decompress_struct cinfo;
  cinfo.err = jpeg_std_error(&err->mgr);
  err->mgr.error_exit = jpeg_error_exit;
  err->mgr.emit_message = jpeg_warning_is_error;
  if (setjmp(err->jmp)) {
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  jpeg_create_decompress(&cinfo);
  jpeg_stdio_src(&cinfo, f);
  jpeg_read_header(&cinfo, TRUE);
  if (cinfo.jpeg_color_space == JCS_CMYK || cinfo.jpeg_color_space == JCS_YCCK) {
    std::snprintf(err->msg, sizeof(err->msg), "CMYK JPEG is not supported");
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  cinfo.out_color_space = JCS_RGB;  // grey and YCbCr both come out as 3 channels
  jpeg_start_decompress(&cinfo);
  int64_t w = cinfo.output_width, h = cinfo.output_height;
  if (w <= 0 || h <= 0 || w > kMaxSide || h > kMaxSide || w * h > kMaxPixels ||
      cinfo.output_components != 3) {
    std::snprintf(err->msg, sizeof(err->msg), "image size or layout is invalid");
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  img->width = int(w);
  img->height = int(h);
  // Reserved, then filled row by row: a header that declares 10k x 14k pixels over a few bytes
  // of data (fuzz/known_slow/) fails at its first missing row instead of first zero-filling
  // hundreds of megabytes.
  img->rgb.clear();
  img->rgb.reserve(size_t(w) * h * 3);
  while (cinfo.output_scanline < cinfo.output_height) {
    const size_t at = img->rgb.size();
    img->rgb.resize(at + size_t(w) * 3);
    JSAMPROW row = img->rgb.data() + at;
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return true;
}


FilePtr open_image(const std::string& path, unsigned char magic[8], size_t* n) {
  FilePtr f(fopen(path.c_str(), "rb"));
  if (!f) throw file_error(path, std::string("cannot open image: ") + std::strerror(errno));
  *n = fread(magic, 1, 8, f.get());
  rewind(f.get());
  return f;
}

bool is_png(const unsigned char magic[8], size_t n) { return n == 8 && png_sig_cmp(magic, 0, 8) == 0; }

RgbImage read_rgb(const std::string& path, bool png_only) {
  unsigned char magic[8] = {0};
  size_t n = 0;
  FilePtr f = open_image(path, magic, &n);
  RgbImage img;
  if (is_png(magic, n)) {
    auto err = std::make_unique<PngErr>();
    err->msg[0] = 0;
    std::vector<png_bytep> rows;
    if (!decode_png(f.get(), PngTarget{&img, nullptr}, &rows, err.get()))
      throw file_error(path, std::string("cannot decode PNG: ") + err->msg);
  } else if (png_only) {
    throw file_error(path, "not a PNG file");
  } else if (n >= 3 && magic[0] == 0xFF && magic[1] == 0xD8 && magic[2] == 0xFF) {
    auto err = std::make_unique<JpegErr>();
    err->msg[0] = 0;
    if (!decode_jpeg(f.get(), &img, err.get()))
      throw file_error(path, std::string("cannot decode JPEG: ") + err->msg);
  } else {
    throw file_error(path, "not a PNG or JPEG file");
  }
  check_dims(path, img.width, img.height);
  return img;
}

}  // namespace

RgbImage read_image(const std::string& path) { return read_rgb(path, false); }
RgbImage read_png(const std::string& path) { return read_rgb(path, true); }

Grey16Image read_png_grey16(const std::string& path) {
  unsigned char magic[8] = {0};
  size_t n = 0;
  FilePtr f = open_image(path, magic, &n);
  if (!is_png(magic, n)) throw file_error(path, "not a PNG file");
  auto err = std::make_unique<PngErr>();
  err->msg[0] = 0;
  Grey16Image img;
  std::vector<png_bytep> rows;
  if (!decode_png(f.get(), PngTarget{nullptr, &img}, &rows, err.get()))
    throw file_error(path, std::string("cannot decode 16-bit grey PNG: ") + err->msg);
  return img;
}

}  // namespace ffvo::model
