// Reader for .ffvo weight blobs: one mmap of the file, every offset and size checked with
// overflow-safe arithmetic before anything is dereferenced, tensors handed out zero-copy.
// The byte layout is in docs/blob_format.md; the writer is ffvo/quant/blob_writer.h.
//
//   ffvo::Blob blob("model.ffvo");
//   ffvo::Json cfg = blob.meta_json(ffvo::kBlobKeyConfig);
//   const ffvo::BlobTensor& w = blob.get("decoder.3.attn.qkv.weight");
//   const int8_t* q = static_cast<const int8_t*>(w.data);      // points into the mapping
//   const ffvo::BlobTensor* s = blob.scale_of(w);              // per-channel f32 scales
//
// Every failure is an ffvo::Error "<path>: <problem>" (naming the tensor where there is one).
#pragma once
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "ffvo/runtime/json.h"
#include "ffvo/runtime/mapped_file.h"
#include "ffvo/runtime/tensor.h"
#include "ffvo/runtime/thread_pool.h"

namespace ffvo {

// ---- format constants (docs/blob_format.md) ----
constexpr char kBlobMagic[8] = {'F', 'F', 'V', 'O', 'B', 'L', 'O', 'B'};
constexpr uint32_t kBlobFormatVersion = 1;     // readers refuse a newer version
constexpr uint32_t kBlobHeaderSize = 128;      // v1 header bytes (the header says its own size)
constexpr uint32_t kBlobTensorEntrySize = 128; // fixed directory entry
constexpr uint32_t kBlobKvEntrySize = 32;      // fixed KV entry
constexpr uint32_t kBlobDefaultAlignment = 64;       // every tensor's data offset
constexpr uint64_t kBlobLargeTensorBytes = 1u << 20; // tensors this big or bigger ...
constexpr uint32_t kBlobLargeAlignment = 4096;       // ... start on a 4 KiB page
constexpr uint32_t kBlobNoTensor = 0xffffffffu;      // "no companion tensor"
constexpr uint32_t kBlobQuantZeroPoint = 1u;         // quant flag: a zero-point tensor is present

// The canonical layout tag. Packed GEMM layouts (e.g. "PACK_S8_NR64_K4_V1") are defined by
// ffvo/runtime/gemm.h; the blob reader treats every tag other than ROWMAJOR as opaque.
constexpr const char* kLayoutRowMajor = "ROWMAJOR";

// Well-known KV keys (values are UTF-8 strings; "config" and "quant_recipe" hold JSON text).
constexpr const char* kBlobKeyConfig = "config";
constexpr const char* kBlobKeyConverterVersion = "converter_version";
constexpr const char* kBlobKeySourceHash = "source_checkpoint_hash";
constexpr const char* kBlobKeyQuantRecipe = "quant_recipe";

// The parsed fixed header (what `ffvo inspect` prints).
struct BlobHeader {
  uint32_t version = 0, header_size = 0, flags = 0, alignment = 0;
  uint32_t n_kv = 0, n_tensors = 0;
  uint64_t kv_offset = 0, kv_size = 0;
  uint64_t dir_offset = 0, dir_size = 0;
  uint64_t strings_offset = 0, strings_size = 0;
  uint64_t data_offset = 0, data_size = 0;
  uint64_t file_size = 0;
  uint32_t meta_crc32c = 0;    // over directory + KV block + string table
  uint32_t header_crc32c = 0;  // over header bytes [0, 124)
};

// One directory entry, resolved. `data` points into the read-only mapping.
struct BlobTensor {
  std::string name;
  DType dtype = DType::F32;
  std::string layout;          // "ROWMAJOR" or an opaque packed tag
  int ndim = 0;
  int64_t dims[kMaxDims] = {0, 0, 0, 0};
  uint32_t scale_index = kBlobNoTensor;  // companion scale tensor (per channel / per group)
  uint32_t zero_index = kBlobNoTensor;   // companion zero-point tensor
  uint32_t group_size = 0;               // 0 = one scale per output channel (dims[0])
  uint32_t quant_flags = 0;              // kBlobQuantZeroPoint
  uint64_t offset = 0;                   // absolute file offset of the data
  uint64_t size = 0;                     // bytes
  uint32_t crc32c = 0;
  const void* data = nullptr;

  int64_t numel() const;
  bool row_major() const { return layout == kLayoutRowMajor; }
  bool quantized() const { return scale_index != kBlobNoTensor; }
  // Contiguous view over the mapping. The memory is PROT_READ: never write through it.
  TensorView view() const;
  std::string shape_string() const;  // "[3072, 1024]"
};

struct BlobOpenOptions {
  bool verify_data = false;  // crc32c of every tensor at open (eager; ~memory bandwidth)
  bool prefetch = false;     // MADV_WILLNEED on the whole mapping (eager page-in)
  ThreadPool* pool = nullptr;  // for verify_data; nullptr = the calling thread only
};

class Blob {
 public:
  explicit Blob(const std::string& path, const BlobOpenOptions& opts = {});
  ~Blob();
  Blob(const Blob&) = delete;
  Blob& operator=(const Blob&) = delete;
  Blob(Blob&&) noexcept;
  Blob& operator=(Blob&&) noexcept;

  const std::string& path() const { return file_.path(); }
  const BlobHeader& header() const { return header_; }
  const uint8_t* mapping() const { return file_.data(); }
  uint64_t file_size() const { return file_.size(); }

  // KV metadata, in file order.
  const std::vector<std::pair<std::string, std::string>>& metadata() const { return kv_; }
  const std::string* find_meta(const std::string& key) const;   // nullptr when absent
  const std::string& meta(const std::string& key) const;        // throws naming file + key
  Json meta_json(const std::string& key) const;                 // parses; errors name the key

  // Tensors, in file (forward-execution) order.
  size_t n_tensors() const { return tensors_.size(); }
  const BlobTensor& tensor(size_t i) const { return tensors_.at(i); }
  const std::vector<BlobTensor>& tensors() const { return tensors_; }
  const BlobTensor* find(const std::string& name) const;        // nullptr when absent
  const BlobTensor& get(const std::string& name) const;         // throws naming file + tensor
  const BlobTensor* scale_of(const BlobTensor& t) const;        // nullptr when unquantized
  const BlobTensor* zero_point_of(const BlobTensor& t) const;   // nullptr when none

  // crc32c of one tensor's data (lazy: done once per tensor, then remembered; thread-safe).
  // Throws "<path>: tensor '<name>' is corrupt: crc32c ... expected ...".
  void verify(const BlobTensor& t) const;
  // Every tensor (in parallel on `pool` when given); throws for the first corrupt one in file
  // order. Costs ~0.1 s per GB of CPU with SSE4.2 (0.6 s with the table), plus the page-in.
  void verify_all(ThreadPool* pool = nullptr) const;
  // Drops the pages of a tensor that was repacked elsewhere (MADV_DONTNEED; the mapping stays
  // valid and re-reads from the file if touched again).
  void release(const BlobTensor& t) const;

 private:
  void parse(const BlobOpenOptions& opts);
  size_t index_of(const BlobTensor& t) const;

  MappedFile file_;
  BlobHeader header_;
  std::vector<std::pair<std::string, std::string>> kv_;
  std::vector<BlobTensor> tensors_;
  std::unordered_map<std::string, size_t> by_name_;
  std::unique_ptr<std::atomic<bool>[]> verified_;
};

// ---- on-disk records, shared with the writer (ffvo/quant/blob_writer.h) ----
// String references are (offset, length) into the string table; data offsets are absolute.
struct BlobTensorRecord {
  uint64_t name_offset = 0;
  uint32_t name_length = 0;
  uint8_t dtype = 0, ndim = 0;
  uint64_t layout_offset = 0;
  uint32_t layout_length = 0;
  uint32_t group_size = 0;
  int64_t dims[kMaxDims] = {0, 0, 0, 0};
  uint64_t data_offset = 0, byte_size = 0;
  uint32_t crc32c = 0, scale_index = kBlobNoTensor, zero_index = kBlobNoTensor, quant_flags = 0;
};
constexpr uint32_t kBlobValueString = 1;  // the only KV value type in version 1
struct BlobKvRecord {
  uint64_t key_offset = 0;
  uint32_t key_length = 0;
  uint32_t value_type = kBlobValueString;
  uint64_t value_offset = 0, value_length = 0;
};
// Little-endian encoders: out must hold kBlobHeaderSize / kBlobTensorEntrySize /
// kBlobKvEntrySize bytes. encode_blob_header computes and stores header_crc32c.
void encode_blob_header(const BlobHeader& h, uint8_t* out);
void encode_blob_tensor(const BlobTensorRecord& r, uint8_t* out);
void encode_blob_kv(const BlobKvRecord& r, uint8_t* out);
// Offset of the header checksum field (it covers bytes [0, kBlobHeaderCrcOffset)).
constexpr uint32_t kBlobHeaderCrcOffset = 124;

// Checks that `path` begins with the blob magic (cheap; for tools that accept several formats).
bool looks_like_blob(const std::string& path);

}  // namespace ffvo
