// The .ffvo blob reader. Nothing in the mapping is trusted: each offset and size is checked
// with overflow-safe arithmetic before it is used, in an order that gives each kind of damage
// its own message (truncation is reported for the first section or tensor it cuts).
#include "ffvo/runtime/blob.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <unordered_set>

#include "ffvo/runtime/crc32c.h"
#include "ffvo/runtime/error.h"

namespace ffvo {
namespace {

uint32_t get32(const uint8_t* p) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
uint64_t get64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

std::string num(uint64_t v) { return std::to_string(v); }

std::string hex32(uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08x", v);
  return b;
}

// The first 8 bytes as text when printable, else as hex: what the user actually gave us.
std::string describe_magic(const uint8_t* p, size_t n) {
  bool printable = true;
  for (size_t i = 0; i < n; ++i) printable = printable && p[i] >= 0x20 && p[i] < 0x7f;
  std::string s;
  if (printable) return "'" + std::string(reinterpret_cast<const char*>(p), n) + "'";
  for (size_t i = 0; i < n; ++i) {
    char b[4];
    std::snprintf(b, sizeof b, "%02x", p[i]);
    s += b;
  }
  return "0x" + s;
}

bool is_pow2(uint64_t v) { return v && !(v & (v - 1)); }

bool valid_layout_tag(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s)
    if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

bool all_zero(const uint8_t* p, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (p[i]) return false;
  return true;
}

}  // namespace

int64_t BlobTensor::numel() const {
  int64_t n = 1;
  for (int i = 0; i < ndim; ++i) n *= dims[i];
  return n;
}

TensorView BlobTensor::view() const {
  return TensorView::make(const_cast<void*>(data), dtype, ndim, dims);
}

std::string BlobTensor::shape_string() const {
  std::string s = "[";
  for (int i = 0; i < ndim; ++i) s += (i ? ", " : "") + std::to_string(dims[i]);
  return s + "]";
}

Blob::Blob(const std::string& path, const BlobOpenOptions& opts) : file_(path) { parse(opts); }
Blob::~Blob() = default;
Blob::Blob(Blob&&) noexcept = default;
Blob& Blob::operator=(Blob&&) noexcept = default;

void Blob::parse(const BlobOpenOptions& opts) {
  const std::string& path = file_.path();
  const uint8_t* base = file_.data();
  const uint64_t fsize = file_.size();
  auto fail = [&](const std::string& problem) -> Error { return file_error(path, problem); };

  // ---- header ----
  if (fsize == 0) throw fail("not an FFVO blob: the file is empty");
  if (fsize < 8 || std::memcmp(base, kBlobMagic, 8) != 0)
    throw fail("not an FFVO blob (magic " + describe_magic(base, std::min<uint64_t>(fsize, 8)) +
               ", expected 'FFVOBLOB')");
  if (fsize < 16)
    throw fail("truncated: the header needs " + num(kBlobHeaderSize) + " bytes but the file has " +
               num(fsize));
  BlobHeader& h = header_;
  h.version = get32(base + 8);
  h.header_size = get32(base + 12);
  if (h.version == 0) throw fail("invalid format version 0");
  if (h.version > kBlobFormatVersion)
    throw fail("format version " + num(h.version) + " is newer than this build (" +
               num(kBlobFormatVersion) + "); rebuild ffvo or convert the model again");
  if (h.header_size != kBlobHeaderSize)
    throw fail("header size " + num(h.header_size) + " is wrong for format version " +
               num(h.version) + " (expected " + num(kBlobHeaderSize) + ")");
  if (fsize < kBlobHeaderSize)
    throw fail("truncated: the header needs " + num(kBlobHeaderSize) + " bytes but the file has " +
               num(fsize));
  h.header_crc32c = get32(base + kBlobHeaderCrcOffset);
  uint32_t hcrc = crc32c(base, kBlobHeaderCrcOffset);
  if (hcrc != h.header_crc32c)
    throw fail("header checksum mismatch (stored " + hex32(h.header_crc32c) + ", computed " +
               hex32(hcrc) + "): the header is damaged");
  h.flags = get32(base + 16);
  h.alignment = get32(base + 20);
  h.n_kv = get32(base + 24);
  h.n_tensors = get32(base + 28);
  h.kv_offset = get64(base + 32);
  h.kv_size = get64(base + 40);
  h.dir_offset = get64(base + 48);
  h.dir_size = get64(base + 56);
  h.strings_offset = get64(base + 64);
  h.strings_size = get64(base + 72);
  h.data_offset = get64(base + 80);
  h.data_size = get64(base + 88);
  h.file_size = get64(base + 96);
  h.meta_crc32c = get32(base + 104);
  if (h.flags != 0) throw fail("unknown header flags " + hex32(h.flags) + " (version 1 has none)");
  if (!all_zero(base + 108, 16)) throw fail("reserved header bytes 108..123 are not zero");
  if (!is_pow2(h.alignment) || h.alignment < 64 || h.alignment > 65536)
    throw fail("alignment " + num(h.alignment) + " is not a power of two in [64, 65536]");

  // ---- sections: each inside the file, after the header, not overlapping ----
  struct Section { const char* what; uint64_t off, size; };
  if (h.dir_size != uint64_t(h.n_tensors) * kBlobTensorEntrySize)
    throw fail("tensor directory size " + num(h.dir_size) + " does not match " +
               num(h.n_tensors) + " entries of " + num(kBlobTensorEntrySize) + " bytes");
  if (h.kv_size != uint64_t(h.n_kv) * kBlobKvEntrySize)
    throw fail("KV block size " + num(h.kv_size) + " does not match " + num(h.n_kv) +
               " entries of " + num(kBlobKvEntrySize) + " bytes");
  Section sections[] = {{"tensor directory", h.dir_offset, h.dir_size},
                        {"KV block", h.kv_offset, h.kv_size},
                        {"string table", h.strings_offset, h.strings_size},
                        {"data section", h.data_offset, h.data_size}};
  for (const Section& s : sections) {
    uint64_t end;
    if (__builtin_add_overflow(s.off, s.size, &end))
      throw fail(std::string(s.what) + " offset " + num(s.off) + " + size " + num(s.size) +
                 " overflows");
    if (s.off < kBlobHeaderSize && s.size > 0)
      throw fail(std::string(s.what) + " at offset " + num(s.off) + " overlaps the header");
    // The data section's end is checked after the tensors, so that a truncated file names
    // the first tensor it cuts.
    if (&s != &sections[3] && end > fsize)
      throw fail(std::string("truncated: ") + s.what + " ends at " + num(end) +
                 " but the file has " + num(fsize) + " bytes");
  }
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) {
      const Section &x = sections[a], &y = sections[b];
      if (x.size && y.size && x.off < y.off + y.size && y.off < x.off + x.size)
        throw fail(std::string(x.what) + " and " + y.what + " overlap");
    }
  if (h.data_offset % h.alignment != 0)
    throw fail("data section offset " + num(h.data_offset) + " is not aligned to " +
               num(h.alignment));

  // ---- metadata checksum (directory + KV + strings), before any entry is interpreted ----
  uint32_t mcrc = crc32c(base + h.dir_offset, h.dir_size);
  mcrc = crc32c(base + h.kv_offset, h.kv_size, mcrc);
  mcrc = crc32c(base + h.strings_offset, h.strings_size, mcrc);
  if (mcrc != h.meta_crc32c)
    throw fail("metadata checksum mismatch (stored " + hex32(h.meta_crc32c) + ", computed " +
               hex32(mcrc) + "): the tensor directory, KV block or string table is damaged");

  const uint8_t* strings = base + h.strings_offset;
  auto get_string = [&](uint64_t off, uint64_t len, const std::string& what) {
    uint64_t end;
    if (__builtin_add_overflow(off, len, &end) || end > h.strings_size)
      throw fail(what + " (offset " + num(off) + ", length " + num(len) +
                 ") lies outside the string table (" + num(h.strings_size) + " bytes)");
    return std::string(reinterpret_cast<const char*>(strings + off), size_t(len));
  };

  // ---- KV ----
  kv_.reserve(h.n_kv);
  std::unordered_set<std::string> keys;  // a hash set: a hostile file may hold millions of keys
  for (uint32_t i = 0; i < h.n_kv; ++i) {
    const uint8_t* e = base + h.kv_offset + uint64_t(i) * kBlobKvEntrySize;
    std::string key = get_string(get64(e), get32(e + 8), "KV entry " + num(i) + " key");
    if (key.empty()) throw fail("KV entry " + num(i) + " has an empty key");
    uint32_t type = get32(e + 12);
    if (type != kBlobValueString)
      throw fail("KV '" + key + "' has unknown value type " + num(type));
    std::string value = get_string(get64(e + 16), get64(e + 24), "KV '" + key + "' value");
    if (!keys.insert(key).second) throw fail("duplicate KV key '" + key + "'");
    kv_.emplace_back(std::move(key), std::move(value));
  }

  // ---- tensor directory ----
  tensors_.resize(h.n_tensors);
  by_name_.reserve(h.n_tensors);
  for (uint32_t i = 0; i < h.n_tensors; ++i) {
    const uint8_t* e = base + h.dir_offset + uint64_t(i) * kBlobTensorEntrySize;
    BlobTensor& t = tensors_[i];
    t.name = get_string(get64(e), get32(e + 8), "tensor " + num(i) + " name");
    if (t.name.empty()) throw fail("tensor " + num(i) + " has an empty name");
    const std::string tn = "tensor '" + t.name + "'";
    if (!by_name_.emplace(t.name, i).second)
      throw fail("duplicate tensor name '" + t.name + "' (entries " + num(by_name_[t.name]) +
                 " and " + num(i) + ")");
    uint8_t dt = e[12];
    if (dt > uint8_t(DType::S32)) throw fail(tn + " has unknown dtype code " + num(dt));
    t.dtype = DType(dt);
    t.ndim = e[13];
    if (t.ndim > kMaxDims)
      throw fail(tn + " has " + num(uint64_t(t.ndim)) + " dimensions (at most " +
                 num(kMaxDims) + ")");
    if (e[14] || e[15] || !all_zero(e + 96, 32))
      throw fail(tn + ": reserved directory bytes are not zero");
    t.layout = get_string(get64(e + 16), get32(e + 24), tn + " layout tag");
    if (!valid_layout_tag(t.layout))
      throw fail(tn + " has an invalid layout tag '" + t.layout +
                 "' (1-64 characters from A-Z, 0-9, _)");
    t.group_size = get32(e + 28);
    uint64_t numel = 1;
    for (int d = 0; d < kMaxDims; ++d) {
      int64_t v = int64_t(get64(e + 32 + 8 * d));
      if (d >= t.ndim) {
        if (v != 0) throw fail(tn + ": unused dimension " + num(d) + " is not zero");
        continue;
      }
      if (v < 0) throw fail(tn + " has a negative dimension " + std::to_string(v));
      t.dims[d] = v;
      if (__builtin_mul_overflow(numel, uint64_t(v), &numel))
        throw fail(tn + ": element count of shape " + t.shape_string() + " overflows");
    }
    if (numel > uint64_t(INT64_MAX))  // numel() is signed
      throw fail(tn + ": element count of shape " + t.shape_string() + " overflows");
    t.offset = get64(e + 64);
    t.size = get64(e + 72);
    t.crc32c = get32(e + 80);
    t.scale_index = get32(e + 84);
    t.zero_index = get32(e + 88);
    t.quant_flags = get32(e + 92);

    uint64_t end;
    if (__builtin_add_overflow(t.offset, t.size, &end))
      throw fail(tn + ": data offset " + num(t.offset) + " + size " + num(t.size) + " overflows");
    uint64_t need_align = t.size >= kBlobLargeTensorBytes ? kBlobLargeAlignment : h.alignment;
    if (need_align < h.alignment) need_align = h.alignment;
    if (t.offset % need_align != 0)
      throw fail(tn + " data offset " + num(t.offset) + " is not aligned to " + num(need_align));
    if (end > fsize)
      throw fail("truncated: " + tn + " data ends at " + num(end) + " but the file has " +
                 num(fsize) + " bytes");
    if (t.offset < h.data_offset || end > h.data_offset + h.data_size)
      throw fail(tn + " data [" + num(t.offset) + ", " + num(end) +
                 ") lies outside the data section [" + num(h.data_offset) + ", " +
                 num(h.data_offset + h.data_size) + ")");
    if (t.row_major()) {
      uint64_t bytes = 0;
      if (__builtin_mul_overflow(numel, uint64_t(dtype_size(t.dtype)), &bytes))
        throw fail(tn + ": byte count of shape " + t.shape_string() + " overflows");
      if (bytes != t.size)
        throw fail(tn + " size mismatch: shape " + t.shape_string() + " of " +
                   dtype_name(t.dtype) + " needs " + num(bytes) + " bytes but the entry says " +
                   num(t.size));
    } else if (numel > 0 && t.size == 0) {
      throw fail(tn + " (layout " + t.layout + ") has shape " + t.shape_string() +
                 " but no data");
    }
    t.data = base + t.offset;
  }
  if (h.data_offset + h.data_size > fsize)  // no overflow: checked with the sections
    throw fail("truncated: data section ends at " + num(h.data_offset + h.data_size) +
               " but the file has " + num(fsize) + " bytes");
  if (h.file_size != fsize)
    throw fail(fsize < h.file_size
                   ? "truncated: the header says " + num(h.file_size) + " bytes but the file has " +
                         num(fsize)
                   : "the file has " + num(fsize) + " bytes but the header says " +
                         num(h.file_size) + " (trailing data)");

  // ---- no two tensors share bytes ----
  std::vector<uint32_t> order;
  order.reserve(tensors_.size());
  for (uint32_t i = 0; i < tensors_.size(); ++i)
    if (tensors_[i].size) order.push_back(i);
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return tensors_[a].offset < tensors_[b].offset; });
  for (size_t k = 1; k < order.size(); ++k) {
    const BlobTensor& a = tensors_[order[k - 1]];
    const BlobTensor& b = tensors_[order[k]];
    if (b.offset < a.offset + a.size)
      throw fail("tensors '" + a.name + "' [" + num(a.offset) + ", " + num(a.offset + a.size) +
                 ") and '" + b.name + "' [" + num(b.offset) + ", " + num(b.offset + b.size) +
                 ") overlap");
  }

  // ---- quantization companions ----
  for (uint32_t i = 0; i < tensors_.size(); ++i) {
    const BlobTensor& t = tensors_[i];
    const std::string tn = "tensor '" + t.name + "'";
    if (t.quant_flags & ~kBlobQuantZeroPoint)
      throw fail(tn + " has unknown quantization flags " + hex32(t.quant_flags));
    bool has_zp_flag = t.quant_flags & kBlobQuantZeroPoint;
    if (has_zp_flag != (t.zero_index != kBlobNoTensor))
      throw fail(tn + ": the zero-point flag and the zero-point tensor index disagree");
    if (t.scale_index == kBlobNoTensor) {
      if (t.zero_index != kBlobNoTensor || t.group_size != 0)
        throw fail(tn + " has zero-point or group parameters but no scale tensor");
      continue;
    }
    if (t.ndim < 1) throw fail(tn + " is quantized but has no output-channel dimension");
    uint64_t groups = 1;
    if (t.group_size) {  // dims < 2^63 and group_size < 2^32: the sum cannot wrap
      uint64_t k = uint64_t(t.dims[t.ndim - 1]);
      groups = (k + t.group_size - 1) / t.group_size;
    }
    uint64_t want = 0;
    if (__builtin_mul_overflow(uint64_t(t.dims[0]), groups, &want))
      throw fail(tn + ": scale count of shape " + t.shape_string() + " overflows");
    auto check_companion = [&](uint32_t idx, const char* what, bool is_scale) {
      if (idx >= tensors_.size())
        throw fail(tn + ": " + what + " tensor index " + num(idx) + " is out of range (" +
                   num(tensors_.size()) + " tensors)");
      if (idx == i) throw fail(tn + " names itself as its " + what + " tensor");
      const BlobTensor& c = tensors_[idx];
      if (c.scale_index != kBlobNoTensor)
        throw fail(tn + ": its " + what + " tensor '" + c.name + "' is itself quantized");
      if (!c.row_major())
        throw fail(tn + ": its " + what + " tensor '" + c.name + "' is not ROWMAJOR");
      bool float_ok = c.dtype == DType::F32 || c.dtype == DType::F16 || c.dtype == DType::BF16;
      if (is_scale && !float_ok)
        throw fail(tn + ": its scale tensor '" + c.name + "' has dtype " + dtype_name(c.dtype) +
                   " (f32, f16 or bf16 expected)");
      if (uint64_t(c.numel()) != want)
        throw fail(tn + ": its " + what + " tensor '" + c.name + "' has " + num(c.numel()) +
                   " elements, expected " + num(want) +
                   (t.group_size ? " (dims[0] x groups)" : " (one per output channel)"));
    };
    check_companion(t.scale_index, "scale", true);
    if (t.zero_index != kBlobNoTensor) check_companion(t.zero_index, "zero-point", false);
  }

  verified_.reset(new std::atomic<bool>[tensors_.size()]);
  for (size_t i = 0; i < tensors_.size(); ++i) verified_[i] = false;
  file_.advise_sequential();
  if (opts.prefetch) file_.advise_willneed();
  if (opts.verify_data) verify_all(opts.pool);
}

const std::string* Blob::find_meta(const std::string& key) const {
  for (const auto& kv : kv_)
    if (kv.first == key) return &kv.second;
  return nullptr;
}

const std::string& Blob::meta(const std::string& key) const {
  const std::string* v = find_meta(key);
  if (!v) throw file_error(path(), "no metadata key '" + key + "'");
  return *v;
}

Json Blob::meta_json(const std::string& key) const {
  return Json::parse(meta(key), path() + ": metadata '" + key + "'");
}

const BlobTensor* Blob::find(const std::string& name) const {
  auto it = by_name_.find(name);
  return it == by_name_.end() ? nullptr : &tensors_[it->second];
}

const BlobTensor& Blob::get(const std::string& name) const {
  const BlobTensor* t = find(name);
  if (!t) throw file_error(path(), "no tensor '" + name + "'");
  return *t;
}

const BlobTensor* Blob::scale_of(const BlobTensor& t) const {
  return t.scale_index == kBlobNoTensor ? nullptr : &tensors_[t.scale_index];
}

const BlobTensor* Blob::zero_point_of(const BlobTensor& t) const {
  return t.zero_index == kBlobNoTensor ? nullptr : &tensors_[t.zero_index];
}

size_t Blob::index_of(const BlobTensor& t) const {
  if (tensors_.empty() || &t < tensors_.data() || &t >= tensors_.data() + tensors_.size())
    throw file_error(path(), "tensor '" + t.name + "' does not belong to this blob");
  return size_t(&t - tensors_.data());
}

void Blob::verify(const BlobTensor& t) const {
  size_t i = index_of(t);
  if (verified_[i].load(std::memory_order_acquire)) return;
  uint32_t c = crc32c(t.data, size_t(t.size));
  if (c != t.crc32c)
    throw file_error(path(), "tensor '" + t.name + "' is corrupt: crc32c " + hex32(c) +
                                 ", expected " + hex32(t.crc32c));
  verified_[i].store(true, std::memory_order_release);
}

void Blob::verify_all(ThreadPool* pool) const {
  // Workers only record mismatches (the pool does not carry exceptions); the throw happens
  // here, for the first bad tensor in file order, so the message does not depend on timing.
  std::vector<uint8_t> bad(tensors_.size(), 0);
  parallel_for(pool, int64_t(tensors_.size()), [&](int64_t i, int) {
    const BlobTensor& t = tensors_[size_t(i)];
    if (verified_[size_t(i)].load(std::memory_order_acquire)) return;
    if (crc32c(t.data, size_t(t.size)) == t.crc32c)
      verified_[size_t(i)].store(true, std::memory_order_release);
    else
      bad[size_t(i)] = 1;
  });
  for (size_t i = 0; i < tensors_.size(); ++i)
    if (bad[i]) verify(tensors_[i]);  // throws with the computed and stored values
}

void Blob::release(const BlobTensor& t) const { file_.advise_dontneed(t.offset, t.size); }

bool looks_like_blob(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  char m[8];
  bool ok = std::fread(m, 1, 8, f) == 8 && std::memcmp(m, kBlobMagic, 8) == 0;
  std::fclose(f);
  return ok;
}

}  // namespace ffvo
