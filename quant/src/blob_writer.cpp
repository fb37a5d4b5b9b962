// Lays out and writes a .ffvo blob: header | directory | KV | strings | data (aligned).
// The writer applies the reader's rules up front, so it never produces a file the reader
// refuses, and its errors name the tensor while the caller still knows where it came from.
#include "ffvo/quant/blob_writer.h"

#include <cstring>
#include <map>

#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/blob.h"
#include "ffvo/runtime/crc32c.h"
#include "ffvo/runtime/error.h"

namespace ffvo::quant {
namespace {

uint64_t align_up(uint64_t v, uint64_t a) { return (v + a - 1) / a * a; }

bool valid_layout_tag(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s)
    if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

int64_t numel_of(const std::vector<int64_t>& shape) {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

// Appends strings to the table, sharing repeated ones (layout tags, mostly).
class StringTable {
 public:
  std::pair<uint64_t, uint64_t> add(const std::string& s) {
    auto it = seen_.find(s);
    if (it != seen_.end()) return {it->second, s.size()};
    uint64_t off = bytes_.size();
    bytes_ += s;
    seen_.emplace(s, off);
    return {off, s.size()};
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
  std::map<std::string, uint64_t> seen_;
};

}  // namespace

void BlobWriter::set_meta(const std::string& key, const std::string& value) {
  if (key.empty()) throw Error("blob metadata: empty key");
  for (auto& kv : kv_)
    if (kv.first == key) {
      kv.second = value;
      return;
    }
  kv_.emplace_back(key, value);
}

bool BlobWriter::has_tensor(const std::string& name) const {
  for (const auto& e : tensors_)
    if (e.spec.name == name) return true;
  return false;
}

BlobWriter::Entry& BlobWriter::add_entry(const BlobTensorSpec& spec, size_t bytes) {
  const std::string tn = "tensor '" + spec.name + "'";
  if (spec.name.empty()) throw Error("blob writer: a tensor has an empty name");
  if (spec.name.size() > 0xffffffffu) throw Error(tn + ": name too long");
  if (has_tensor(spec.name)) throw Error("blob writer: duplicate " + tn);
  if (tensors_.size() >= kBlobNoTensor - 1) throw Error("blob writer: too many tensors");
  if (spec.shape.size() > size_t(kMaxDims))
    throw Error(tn + ": " + std::to_string(spec.shape.size()) + " dimensions (at most " +
                std::to_string(kMaxDims) + ")");
  uint64_t numel = 1;
  for (int64_t d : spec.shape) {
    if (d < 0) throw Error(tn + ": negative dimension " + std::to_string(d));
    if (__builtin_mul_overflow(numel, uint64_t(d), &numel))
      throw Error(tn + ": element count overflows");
  }
  if (dtype_size(spec.dtype) == 0) throw Error(tn + ": unknown dtype");
  if (!valid_layout_tag(spec.layout))
    throw Error(tn + ": invalid layout tag '" + spec.layout + "' (1-64 characters from A-Z, 0-9, _)");
  if (spec.layout == kLayoutRowMajor) {
    uint64_t want = 0;
    if (__builtin_mul_overflow(numel, uint64_t(dtype_size(spec.dtype)), &want) || want != bytes)
      throw Error(tn + ": " + std::to_string(bytes) + " bytes given, but " +
                  std::to_string(numel) + " elements of " + dtype_name(spec.dtype) + " need " +
                  std::to_string(want));
  } else if (numel > 0 && bytes == 0) {
    throw Error(tn + ": layout " + spec.layout + " with a non-empty shape but no data");
  }
  if (spec.scale_tensor.empty() && (!spec.zero_point_tensor.empty() || spec.group_size))
    throw Error(tn + ": zero point or group size given without a scale tensor");
  if (!spec.scale_tensor.empty() && spec.shape.empty())
    throw Error(tn + ": quantized tensors need an output-channel dimension");
  tensors_.emplace_back();
  Entry& e = tensors_.back();
  e.spec = spec;
  e.bytes = bytes;
  return e;
}

void BlobWriter::add_copy(const BlobTensorSpec& spec, const void* data, size_t bytes) {
  Entry& e = add_entry(spec, bytes);
  e.owned.assign(static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + bytes);
}

void BlobWriter::add_owned(const BlobTensorSpec& spec, std::vector<uint8_t>&& bytes) {
  Entry& e = add_entry(spec, bytes.size());
  e.owned = std::move(bytes);
}

void BlobWriter::add_borrowed(const BlobTensorSpec& spec, const void* data, size_t bytes) {
  Entry& e = add_entry(spec, bytes);
  e.data = data;
}

uint64_t BlobWriter::write(const std::string& path) const {
  const uint32_t n = uint32_t(tensors_.size());
  std::map<std::string, uint32_t> index;
  for (uint32_t i = 0; i < n; ++i) index[tensors_[i].spec.name] = i;

  // Resolve companions with the reader's rules.
  auto resolve = [&](const Entry& t, const std::string& name, bool is_scale) -> uint32_t {
    if (name.empty()) return kBlobNoTensor;
    const char* what = is_scale ? "scale" : "zero-point";
    const std::string tn = path + ": tensor '" + t.spec.name + "'";
    auto it = index.find(name);
    if (it == index.end())
      throw Error(tn + ": its " + what + " tensor '" + name + "' was not added");
    const BlobTensorSpec& c = tensors_[it->second].spec;
    if (c.name == t.spec.name) throw Error(tn + " names itself as its " + what + " tensor");
    if (!c.scale_tensor.empty())
      throw Error(tn + ": its " + what + " tensor '" + name + "' is itself quantized");
    if (c.layout != kLayoutRowMajor)
      throw Error(tn + ": its " + what + " tensor '" + name + "' is not ROWMAJOR");
    if (is_scale && c.dtype != DType::F32 && c.dtype != DType::F16 && c.dtype != DType::BF16)
      throw Error(tn + ": its scale tensor '" + name + "' must be f32, f16 or bf16");
    uint64_t groups = 1;
    if (t.spec.group_size) {
      uint64_t k = uint64_t(t.spec.shape.back());
      groups = (k + t.spec.group_size - 1) / t.spec.group_size;
    }
    uint64_t want = 0;
    if (__builtin_mul_overflow(uint64_t(t.spec.shape[0]), groups, &want))
      throw Error(tn + ": scale count overflows");
    if (uint64_t(numel_of(c.shape)) != want)
      throw Error(tn + ": its " + what + " tensor '" + name + "' has " +
                  std::to_string(numel_of(c.shape)) + " elements, expected " +
                  std::to_string(want));
    return it->second;
  };

  StringTable strings;
  std::vector<BlobTensorRecord> recs(n);
  for (uint32_t i = 0; i < n; ++i) {
    const Entry& e = tensors_[i];
    BlobTensorRecord& r = recs[i];
    auto nm = strings.add(e.spec.name);
    r.name_offset = nm.first;
    r.name_length = uint32_t(nm.second);
    auto lt = strings.add(e.spec.layout);
    r.layout_offset = lt.first;
    r.layout_length = uint32_t(lt.second);
    r.dtype = uint8_t(e.spec.dtype);
    r.ndim = uint8_t(e.spec.shape.size());
    for (size_t d = 0; d < e.spec.shape.size(); ++d) r.dims[d] = e.spec.shape[d];
    r.group_size = e.spec.group_size;
    r.scale_index = resolve(e, e.spec.scale_tensor, true);
    r.zero_index = resolve(e, e.spec.zero_point_tensor, false);
    r.quant_flags = r.zero_index != kBlobNoTensor ? kBlobQuantZeroPoint : 0;
    r.byte_size = e.bytes;
    const void* p = e.owned.empty() ? e.data : e.owned.data();
    r.crc32c = crc32c(p, e.bytes);
  }
  std::vector<BlobKvRecord> kvs(kv_.size());
  for (size_t i = 0; i < kv_.size(); ++i) {
    auto k = strings.add(kv_[i].first);
    auto v = strings.add(kv_[i].second);
    kvs[i].key_offset = k.first;
    kvs[i].key_length = uint32_t(k.second);
    kvs[i].value_offset = v.first;
    kvs[i].value_length = v.second;
  }

  BlobHeader h;
  h.version = kBlobFormatVersion;
  h.header_size = kBlobHeaderSize;
  h.alignment = kBlobDefaultAlignment;
  h.n_kv = uint32_t(kv_.size());
  h.n_tensors = n;
  h.dir_offset = kBlobHeaderSize;
  h.dir_size = uint64_t(n) * kBlobTensorEntrySize;
  h.kv_offset = h.dir_offset + h.dir_size;
  h.kv_size = uint64_t(kvs.size()) * kBlobKvEntrySize;
  h.strings_offset = h.kv_offset + h.kv_size;
  h.strings_size = strings.bytes().size();
  // The data section starts on a page so that file offsets and page offsets agree.
  h.data_offset = align_up(h.strings_offset + h.strings_size, kBlobLargeAlignment);
  uint64_t cursor = h.data_offset;
  for (uint32_t i = 0; i < n; ++i) {
    uint64_t a = recs[i].byte_size >= kBlobLargeTensorBytes ? kBlobLargeAlignment : h.alignment;
    cursor = align_up(cursor, a);
    recs[i].data_offset = cursor;
    cursor += recs[i].byte_size;
  }
  h.data_size = cursor - h.data_offset;
  h.file_size = cursor;

  // Metadata bytes, in the order the checksum covers them: directory, KV, strings.
  std::string meta(size_t(h.dir_size + h.kv_size), '\0');
  for (uint32_t i = 0; i < n; ++i)
    encode_blob_tensor(recs[i], reinterpret_cast<uint8_t*>(&meta[size_t(i) * kBlobTensorEntrySize]));
  for (size_t i = 0; i < kvs.size(); ++i)
    encode_blob_kv(kvs[i], reinterpret_cast<uint8_t*>(&meta[size_t(h.dir_size) + i * kBlobKvEntrySize]));
  meta += strings.bytes();
  h.meta_crc32c = crc32c(meta.data(), meta.size());
  uint8_t head[kBlobHeaderSize];
  encode_blob_header(h, head);

  AtomicFile out(path);
  out.write(head, sizeof head);
  out.write(meta);
  static const uint8_t zeros[kBlobLargeAlignment] = {};
  uint64_t pos = h.strings_offset + h.strings_size;
  for (uint32_t i = 0; i < n; ++i) {
    out.write(zeros, size_t(recs[i].data_offset - pos));  // < 4096 by construction
    const Entry& e = tensors_[i];
    out.write(e.owned.empty() ? e.data : e.owned.data(), e.bytes);
    pos = recs[i].data_offset + e.bytes;
  }
  if (n == 0) out.write(zeros, size_t(h.data_offset - pos));
  out.commit();
  return h.file_size;
}

}  // namespace ffvo::quant
