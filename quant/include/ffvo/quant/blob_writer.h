// Writer for .ffvo weight blobs (format: docs/blob_format.md; reader: ffvo/runtime/blob.h).
// Collects KV metadata and tensors, then write() lays out the file (directory, KV, string
// table, data with 64 B alignment and 4 KiB for tensors >= 1 MiB), computes every crc32c and
// writes through ffvo::AtomicFile, so a failed write leaves no file behind.
//
//   BlobWriter w;
//   w.set_meta(kBlobKeyConfig, cfg.dump());
//   w.add_copy({"blocks.0.qkv.weight", DType::S8, {3072, 1024}, "ROWMAJOR",
//               "blocks.0.qkv.weight_scale"}, q.data(), q.size());
//   w.add_copy({"blocks.0.qkv.weight_scale", DType::F32, {3072}}, s.data(), s.size() * 4);
//   w.write("model.ffvo");
//
// Tensors are written in the order they were added (add them in forward-execution order).
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "ffvo/runtime/tensor.h"

namespace ffvo::quant {

struct BlobTensorSpec {
  BlobTensorSpec() = default;
  // So that {name, dtype, shape} and longer brace lists work without missing-initializer noise.
  BlobTensorSpec(std::string name_, DType dtype_, std::vector<int64_t> shape_,
                 std::string layout_ = "ROWMAJOR", std::string scale_tensor_ = "",
                 std::string zero_point_tensor_ = "", uint32_t group_size_ = 0)
      : name(std::move(name_)), dtype(dtype_), shape(std::move(shape_)),
        layout(std::move(layout_)), scale_tensor(std::move(scale_tensor_)),
        zero_point_tensor(std::move(zero_point_tensor_)), group_size(group_size_) {}

  std::string name;
  DType dtype = DType::F32;
  std::vector<int64_t> shape;            // 0..4 dims
  std::string layout = "ROWMAJOR";       // or an opaque packed tag from ffvo/runtime/gemm.h
  std::string scale_tensor;              // name of the companion scale tensor, "" = none
  std::string zero_point_tensor;         // name of the companion zero-point tensor, "" = none
  uint32_t group_size = 0;               // 0 = per output channel
};

class BlobWriter {
 public:
  // Replaces an existing key. Keys are non-empty.
  void set_meta(const std::string& key, const std::string& value);

  // ROWMAJOR tensors need bytes == numel * dtype size; packed layouts carry their own size.
  // Throws ffvo::Error naming the tensor on a duplicate name, a bad shape or a size mismatch.
  void add_copy(const BlobTensorSpec& spec, const void* data, size_t bytes);
  void add_owned(const BlobTensorSpec& spec, std::vector<uint8_t>&& bytes);
  // `data` must stay valid until write() returns (e.g. a mapped safetensors tensor).
  void add_borrowed(const BlobTensorSpec& spec, const void* data, size_t bytes);

  size_t n_tensors() const { return tensors_.size(); }
  bool has_tensor(const std::string& name) const;

  // Lays out and writes the file; returns its size in bytes. Resolves companion names
  // (throws naming both tensors when one is missing). May be called more than once.
  uint64_t write(const std::string& path) const;

 private:
  struct Entry {
    BlobTensorSpec spec;
    std::vector<uint8_t> owned;
    const void* data = nullptr;
    size_t bytes = 0;
  };
  Entry& add_entry(const BlobTensorSpec& spec, size_t bytes);
  std::vector<std::pair<std::string, std::string>> kv_;
  std::vector<Entry> tensors_;
};

}  // namespace ffvo::quant
