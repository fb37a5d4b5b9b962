// safetensors reader: the header is parsed with ffvo::Json and every entry checked against the
// file before any tensor byte is touched.
#include "ffvo/quant/safetensors.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "ffvo/quant/formats.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"

namespace ffvo::quant {
namespace {

// The reference implementation refuses headers above 100 MB; a real header is ~100 KB.
constexpr uint64_t kMaxHeaderBytes = 100u << 20;

struct DtypeInfo {
  const char* name;
  size_t size;
  bool supported;
  DType dtype;
};

constexpr DtypeInfo kDtypes[] = {
    {"F32", 4, true, DType::F32},     {"F16", 2, true, DType::F16},
    {"BF16", 2, true, DType::BF16},   {"F64", 8, false, DType::F32},
    {"I64", 8, false, DType::F32},    {"U64", 8, false, DType::F32},
    {"I32", 4, false, DType::F32},    {"U32", 4, false, DType::F32},
    {"I16", 2, false, DType::F32},    {"U16", 2, false, DType::F32},
    {"I8", 1, false, DType::F32},     {"U8", 1, false, DType::F32},
    {"BOOL", 1, false, DType::F32},   {"F8_E4M3", 1, false, DType::F32},
    {"F8_E5M2", 1, false, DType::F32},
};

const DtypeInfo* lookup_dtype(const std::string& s) {
  for (const auto& d : kDtypes)
    if (s == d.name) return &d;
  return nullptr;
}

uint64_t non_negative(const Json& j, const std::string& what) {
  if (!j.is_number()) throw Error(what + " is " + j.type_name() + ", expected an integer");
  int64_t v;
  try {
    v = j.as_int();
  } catch (const Error&) {
    throw Error(what + " is " + j.dump() + ", expected an integer");
  }
  if (v < 0) throw Error(what + " is negative (" + std::to_string(v) + ")");
  return uint64_t(v);
}

}  // namespace

int64_t SafetensorsTensor::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

std::string SafetensorsTensor::shape_string() const {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

SafetensorsFile::SafetensorsFile(const std::string& path, bool allow_other_dtypes)
    : file_(path) {
  const uint8_t* base = file_.data();
  const uint64_t fsize = file_.size();
  auto fail = [&](const std::string& problem) { return file_error(path, problem); };
  if (fsize < 8)
    throw fail("not a safetensors file: " + std::to_string(fsize) +
               " bytes, too short for the 8-byte header length");
  uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = (n << 8) | base[i];
  if (n > fsize - 8)
    throw fail("not a safetensors file, or truncated: header length " + std::to_string(n) +
               " is larger than the rest of the file (" + std::to_string(fsize - 8) + " bytes)");
  if (n > kMaxHeaderBytes)
    throw fail("header length " + std::to_string(n) + " exceeds the 100 MB limit");
  if (n < 2 || base[8] != '{')
    throw fail("not a safetensors file: the header does not start with '{'");
  header_len_ = n;
  const uint64_t data_begin = 8 + n;
  const uint64_t data_size = fsize - data_begin;

  // Parse errors name the file and the line/column inside the header.
  Json header = Json::parse(reinterpret_cast<const char*>(base + 8), size_t(n), path + ": header");
  if (!header.is_object()) throw fail("header is a JSON " + std::string(header.type_name()) +
                                      ", expected an object");

  for (const auto& member : header.as_object()) {
    const std::string& name = member.first;
    const Json& v = member.second;
    if (name == "__metadata__") {
      if (!v.is_object()) throw fail("__metadata__ is not an object");
      for (const auto& m : v.as_object()) {
        if (!m.second.is_string())
          throw fail("__metadata__ '" + m.first + "' is a " + m.second.type_name() +
                     ", expected a string");
        meta_.emplace_back(m.first, m.second.as_string());
      }
      continue;
    }
    const std::string tn = "tensor '" + name + "'";
    try {
      if (!v.is_object()) throw Error(std::string("entry is a ") + v.type_name() + ", not an object");
      SafetensorsTensor t;
      t.name = name;
      const Json* dt = v.find("dtype");
      const Json* shape = v.find("shape");
      const Json* offs = v.find("data_offsets");
      if (!dt || !dt->is_string()) throw Error("missing or non-string \"dtype\"");
      if (!shape || !shape->is_array()) throw Error("missing or non-array \"shape\"");
      if (!offs || !offs->is_array() || offs->size() != 2)
        throw Error("\"data_offsets\" must be an array [begin, end]");
      t.dtype_name = dt->as_string();
      const DtypeInfo* info = lookup_dtype(t.dtype_name);
      if (!info) throw Error("unknown dtype '" + t.dtype_name + "'");
      if (!info->supported && !allow_other_dtypes)
        throw Error("has dtype " + t.dtype_name +
                    ", which this build does not read (F32, F16 and BF16 are supported)");
      t.supported = info->supported;
      t.dtype = info->dtype;
      uint64_t numel = 1;
      for (size_t i = 0; i < shape->size(); ++i) {
        uint64_t d = non_negative((*shape)[i], "shape[" + std::to_string(i) + "]");
        if (d > uint64_t(INT64_MAX) || __builtin_mul_overflow(numel, d, &numel))
          throw Error("element count of the shape overflows");
        t.shape.push_back(int64_t(d));
      }
      uint64_t begin = non_negative((*offs)[0], "data_offsets[0]");
      uint64_t end = non_negative((*offs)[1], "data_offsets[1]");
      if (end < begin)
        throw Error("data_offsets [" + std::to_string(begin) + ", " + std::to_string(end) +
                    "] end before they begin");
      if (end > data_size)
        throw Error("data_offsets [" + std::to_string(begin) + ", " + std::to_string(end) +
                    "] run past the end of the data (" + std::to_string(data_size) +
                    " bytes; the file may be truncated)");
      uint64_t bytes = 0;
      if (__builtin_mul_overflow(numel, uint64_t(info->size), &bytes))
        throw Error("byte count of shape " + t.shape_string() + " overflows");
      if (bytes != end - begin)
        throw Error("shape " + t.shape_string() + " of " + t.dtype_name + " needs " +
                    std::to_string(bytes) + " bytes but data_offsets span " +
                    std::to_string(end - begin));
      t.offset = data_begin + begin;
      t.size = bytes;
      t.data = base + t.offset;
      by_name_.emplace(name, tensors_.size());
      tensors_.push_back(std::move(t));
    } catch (const Error& e) {
      throw fail(tn + ": " + e.what());
    }
  }

  // No two tensors may share bytes (a crafted header could alias them).
  std::vector<size_t> order;
  for (size_t i = 0; i < tensors_.size(); ++i)
    if (tensors_[i].size) order.push_back(i);
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return tensors_[a].offset < tensors_[b].offset; });
  for (size_t k = 1; k < order.size(); ++k) {
    const auto& a = tensors_[order[k - 1]];
    const auto& b = tensors_[order[k]];
    if (b.offset < a.offset + a.size)
      throw fail("tensors '" + a.name + "' and '" + b.name + "' overlap in the data");
  }
  file_.advise_sequential();
}

const SafetensorsTensor* SafetensorsFile::find(const std::string& name) const {
  auto it = by_name_.find(name);
  return it == by_name_.end() ? nullptr : &tensors_[it->second];
}

const SafetensorsTensor& SafetensorsFile::get(const std::string& name) const {
  const SafetensorsTensor* t = find(name);
  if (!t) throw file_error(path(), "no tensor '" + name + "'");
  return *t;
}

void SafetensorsFile::read_f32(const SafetensorsTensor& t, float* out) const {
  if (!t.supported)
    throw file_error(path(), "tensor '" + t.name + "' has dtype " + t.dtype_name +
                                 ", which cannot be read as f32 (F32, F16 and BF16 are supported)");
  std::string what = path() + ": tensor '" + t.name + "'";
  widen_to_f32(t.dtype, t.data, out, size_t(t.numel()), what.c_str());
}

std::vector<float> SafetensorsFile::read_f32(const std::string& name) const {
  const SafetensorsTensor& t = get(name);
  std::vector<float> out(size_t(t.numel()));
  read_f32(t, out.data());
  return out;
}

bool looks_like_safetensors(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  uint8_t b[9];
  bool ok = std::fread(b, 1, 9, f) == 9 && b[8] == '{';
  std::fclose(f);
  return ok;
}

}  // namespace ffvo::quant
