#include "ffvo/synth/png_io.h"

#include <png.h>

#include <csetjmp>
#include <cstring>

#include "ffvo/runtime/error.h"

namespace ffvo::synth {

namespace {

void write_to_string(png_structp png, png_bytep data, png_size_t n) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), n);
}
void no_flush(png_structp) {}

std::string encode(int width, int height, int color_type, int bit_depth, const std::vector<png_bytep>& rows) {
  std::string out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) throw Error("png: cannot create a writer");
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error("png: encoding failed");
  }
  png_set_write_fn(png, &out, write_to_string, no_flush);
  // Speed matters more than size here (frames are written as fast as they render).
  png_set_compression_level(png, 2);
  png_set_filter(png, 0, PNG_FILTER_SUB);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), bit_depth, color_type,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, const_cast<png_bytepp>(rows.data()));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

struct ReadCursor {
  const std::string* bytes;
  size_t pos;
};
void read_from_string(png_structp png, png_bytep data, png_size_t n) {
  auto* c = static_cast<ReadCursor*>(png_get_io_ptr(png));
  if (c->pos + n > c->bytes->size()) png_error(png, "truncated");
  std::memcpy(data, c->bytes->data() + c->pos, n);
  c->pos += n;
}

}  // namespace

std::string encode_png8(int width, int height, int channels, const uint8_t* data) {
  if (channels != 1 && channels != 3) throw Error("png: 8-bit images need 1 or 3 channels");
  std::vector<png_bytep> rows(static_cast<size_t>(height));
  for (int y = 0; y < height; ++y)
    rows[size_t(y)] = const_cast<png_bytep>(data + size_t(y) * size_t(width) * size_t(channels));
  return encode(width, height, channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, 8, rows);
}

std::string encode_png16(int width, int height, const uint16_t* data) {
  std::vector<uint8_t> be(size_t(width) * size_t(height) * 2);
  for (size_t i = 0; i < size_t(width) * size_t(height); ++i) {
    be[2 * i] = uint8_t(data[i] >> 8);
    be[2 * i + 1] = uint8_t(data[i] & 0xff);
  }
  std::vector<png_bytep> rows(static_cast<size_t>(height));
  for (int y = 0; y < height; ++y) rows[size_t(y)] = be.data() + size_t(y) * size_t(width) * 2;
  return encode(width, height, PNG_COLOR_TYPE_GRAY, 16, rows);
}

DecodedPng decode_png(const std::string& bytes, const std::string& what) {
  if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0)
    throw file_error(what, "not a PNG file");
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) throw Error("png: cannot create a reader");
  png_infop info = png_create_info_struct(png);
  DecodedPng d;
  std::vector<uint8_t> raw;
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw file_error(what, "corrupt PNG data");
  }
  ReadCursor cur{&bytes, 0};
  png_set_read_fn(png, &cur, read_from_string);
  png_read_info(png, info);
  if (png_get_interlace_type(png, info) != PNG_INTERLACE_NONE) png_set_interlace_handling(png);
  if (png_get_color_type(png, info) == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  png_read_update_info(png, info);
  d.width = int(png_get_image_width(png, info));
  d.height = int(png_get_image_height(png, info));
  d.channels = int(png_get_channels(png, info));
  d.bit_depth = int(png_get_bit_depth(png, info));
  const size_t rowbytes = png_get_rowbytes(png, info);
  raw.resize(rowbytes * size_t(d.height));
  std::vector<png_bytep> rows(static_cast<size_t>(d.height));
  for (int y = 0; y < d.height; ++y) rows[size_t(y)] = raw.data() + size_t(y) * rowbytes;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  const size_t n = size_t(d.width) * size_t(d.height) * size_t(d.channels);
  d.samples.resize(n);
  for (size_t i = 0; i < n; ++i)
    d.samples[i] = d.bit_depth == 16 ? uint16_t((raw[2 * i] << 8) | raw[2 * i + 1]) : raw[i];
  return d;
}

}  // namespace ffvo::synth
