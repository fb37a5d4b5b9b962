// Little-endian encoders of the fixed blob records. The byte offsets here are the format:
// they are listed field by field in docs/blob_format.md and decoded in blob.cpp.
#include <cstring>

#include "ffvo/runtime/blob.h"
#include "ffvo/runtime/crc32c.h"

namespace ffvo {
namespace {

void put32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = uint8_t(v >> (8 * i));
}
void put64(uint8_t* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = uint8_t(v >> (8 * i));
}

}  // namespace

void encode_blob_header(const BlobHeader& h, uint8_t* out) {
  std::memset(out, 0, kBlobHeaderSize);
  std::memcpy(out, kBlobMagic, 8);
  put32(out + 8, h.version);
  put32(out + 12, h.header_size);
  put32(out + 16, h.flags);
  put32(out + 20, h.alignment);
  put32(out + 24, h.n_kv);
  put32(out + 28, h.n_tensors);
  put64(out + 32, h.kv_offset);
  put64(out + 40, h.kv_size);
  put64(out + 48, h.dir_offset);
  put64(out + 56, h.dir_size);
  put64(out + 64, h.strings_offset);
  put64(out + 72, h.strings_size);
  put64(out + 80, h.data_offset);
  put64(out + 88, h.data_size);
  put64(out + 96, h.file_size);
  put32(out + 104, h.meta_crc32c);
  // 108..123 reserved, zero
  put32(out + kBlobHeaderCrcOffset, crc32c(out, kBlobHeaderCrcOffset));
}

void encode_blob_tensor(const BlobTensorRecord& r, uint8_t* out) {
  std::memset(out, 0, kBlobTensorEntrySize);
  put64(out + 0, r.name_offset);
  put32(out + 8, r.name_length);
  out[12] = r.dtype;
  out[13] = r.ndim;
  // 14..15 reserved
  put64(out + 16, r.layout_offset);
  put32(out + 24, r.layout_length);
  put32(out + 28, r.group_size);
  for (int i = 0; i < kMaxDims; ++i) put64(out + 32 + 8 * i, uint64_t(r.dims[i]));
  put64(out + 64, r.data_offset);
  put64(out + 72, r.byte_size);
  put32(out + 80, r.crc32c);
  put32(out + 84, r.scale_index);
  put32(out + 88, r.zero_index);
  put32(out + 92, r.quant_flags);
  // 96..127 reserved
}

void encode_blob_kv(const BlobKvRecord& r, uint8_t* out) {
  std::memset(out, 0, kBlobKvEntrySize);
  put64(out + 0, r.key_offset);
  put32(out + 8, r.key_length);
  put32(out + 12, r.value_type);
  put64(out + 16, r.value_offset);
  put64(out + 24, r.value_length);
}

}  // namespace ffvo
