// Reader for .safetensors checkpoints: an 8-byte little-endian header length N, N bytes of
// JSON {name: {"dtype", "shape", "data_offsets": [begin, end]}, "__metadata__": {k: v}}, then
// the raw little-endian data (offsets relative to the end of the header). The file is mapped
// read-only; every offset is checked before use. F32, F16 and BF16 are accepted (BF16 widens
// to f32 exactly); any other dtype is refused at open with the tensor's name, unless
// `allow_other_dtypes` (for `ffvo inspect`), which lists them but refuses to read them.
#pragma once
#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "ffvo/runtime/mapped_file.h"
#include "ffvo/runtime/tensor.h"

namespace ffvo::quant {

struct SafetensorsTensor {
  std::string name;
  std::string dtype_name;  // as written: "F32", "BF16", "I64", ...
  bool supported = false;  // F32 / F16 / BF16
  DType dtype = DType::F32;  // valid when supported
  std::vector<int64_t> shape;
  uint64_t offset = 0;     // absolute file offset
  uint64_t size = 0;       // bytes
  const void* data = nullptr;
  int64_t numel() const;
  std::string shape_string() const;  // "[1024, 3, 14, 14]"
};

class SafetensorsFile {
 public:
  explicit SafetensorsFile(const std::string& path, bool allow_other_dtypes = false);

  const std::string& path() const { return file_.path(); }
  uint64_t file_size() const { return file_.size(); }
  uint64_t header_size() const { return header_len_; }
  // Tensors in header order (the order the JSON lists them).
  const std::vector<SafetensorsTensor>& tensors() const { return tensors_; }
  const SafetensorsTensor* find(const std::string& name) const;  // nullptr when absent
  const SafetensorsTensor& get(const std::string& name) const;   // throws naming file + tensor
  const std::vector<std::pair<std::string, std::string>>& metadata() const { return meta_; }

  // Widened copy as f32. Throws for unsupported dtypes, naming file + tensor.
  std::vector<float> read_f32(const std::string& name) const;
  void read_f32(const SafetensorsTensor& t, float* out) const;  // out: t.numel() floats

  const MappedFile& mapping() const { return file_; }

 private:
  MappedFile file_;
  uint64_t header_len_ = 0;
  std::vector<SafetensorsTensor> tensors_;
  std::unordered_map<std::string, size_t> by_name_;
  std::vector<std::pair<std::string, std::string>> meta_;
};

// Checks the first bytes look like a safetensors header (length + '{'); cheap.
bool looks_like_safetensors(const std::string& path);

}  // namespace ffvo::quant
