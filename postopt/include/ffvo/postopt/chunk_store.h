// Per-chunk network outputs on disk, so that post-optimization can re-run alone from them
// (`ffvo postopt DIR`) and so that a drive of any length never has to sit in memory.
//
// A chunk folder DIR holds
//   manifest.json          run description + one entry per committed chunk (file, bytes, crc)
//   chunk_000000.ffc ...   sequential chunks (the regular sliding windows)
//   loop_000000.ffc ...    loop chunks (the network re-run on frames from both ends of a loop)
// Each .ffc file is written through ffvo::AtomicFile (temp name, fsync, rename) and only then
// listed in manifest.json (rewritten atomically too). An interrupted run therefore leaves either
// a complete, listed chunk or an unlisted file that is ignored - never a half chunk that looks
// complete. The byte layout is documented in docs/long_horizon.md ("Chunk files").
//
// Contents of one chunk (N frames, H x W point-map pixels, D-dim features):
//   frames       N global frame indices (int64), strictly increasing within a sequential chunk
//   poses        N camera-to-world 4x4 (f64) in the chunk's own gauge (its own Sim(3) frame)
//   points       N x H x W x 3 local point maps, camera frame of each frame (stored f32 or f16)
//   conf_logits  N x H x W confidence logits (f32); weight = sigmoid(logit)
//   features     N x D per-frame descriptors for loop detection (f32; need not be normalised)
//   colors       optional N x H x W x 3 RGB u8
// Every section carries a CRC-32C; a damaged, truncated or missing file is an ffvo::Error naming
// the file and the section.
#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace ffvo::postopt {

enum class ChunkKind { kSequential, kLoop };
enum class PointStorage { kF32, kF16 };

struct ChunkData {
  ChunkKind kind = ChunkKind::kSequential;
  int64_t id = 0;                        // sequential: chunk number k; loop: loop number
  std::vector<int64_t> frames;           // N global frame indices
  std::vector<Eigen::Isometry3d> poses;  // N camera-to-world, chunk gauge
  int height = 0, width = 0;             // point-map resolution
  std::vector<float> points;             // N*H*W*3 local points (empty when not loaded)
  std::vector<float> conf_logits;        // N*H*W (empty when not loaded)
  int feature_dim = 0;
  std::vector<float> features;           // N*D
  std::vector<uint8_t> colors;           // empty, or N*H*W*3

  size_t n_frames() const { return frames.size(); }
  size_t pixels() const { return size_t(height) * size_t(width); }
  // Pixel `p` of frame slot `f` in the chunk's world gauge: poses[f] * local point.
  Eigen::Vector3d world_point(size_t f, size_t p) const;
  // Throws ffvo::Error (prefixed by `what`) when sizes disagree or values are not finite.
  void validate(const std::string& what) const;
};

// Run-level facts recorded in the manifest (a resumed or re-opened store must agree).
struct ChunkRunInfo {
  int64_t n_frames = 0;       // frames in the whole input
  int chunk_size = 120;
  int overlap = 60;
  std::string source;         // free text: input video / image folder
  std::string model;          // free text: model file name or "simulated"
};

struct ChunkEntry {
  ChunkKind kind = ChunkKind::kSequential;
  int64_t id = 0;
  std::string file;           // relative to the store folder
  uint64_t bytes = 0;
  uint32_t header_crc = 0;
  std::vector<int64_t> frames;
};

// Which sections read() loads: frames, poses and features are always loaded (they are small).
enum ChunkParts : unsigned {
  kChunkMeta = 0u,
  kChunkPoints = 1u,
  kChunkConf = 2u,
  kChunkColors = 4u,
  kChunkAll = 7u,
};

class ChunkStore {
 public:
  // Makes `dir` (and parents) and an empty manifest. With `resume`, an existing manifest whose
  // run info matches is kept (its chunks stay committed); a mismatch is an error naming it.
  static ChunkStore create(const std::string& dir, const ChunkRunInfo& info, bool resume = false);
  // Opens an existing store; every listed file must exist with its recorded size.
  static ChunkStore open(const std::string& dir);

  const std::string& dir() const { return dir_; }
  const ChunkRunInfo& info() const { return info_; }
  const std::vector<ChunkEntry>& entries() const { return entries_; }
  std::vector<const ChunkEntry*> entries_of(ChunkKind kind) const;  // sorted by id
  const ChunkEntry* find(ChunkKind kind, int64_t id) const;         // nullptr when absent

  // Writes the chunk file atomically, then re-writes the manifest listing it. Replaces an entry
  // with the same kind and id. Validates the data first.
  void put(const ChunkData& chunk, PointStorage storage = PointStorage::kF16);
  // A store opened while the frames still come in (ffvo::Pipeline online) records the frames
  // seen so far; this re-writes the manifest with the new count (at least every listed frame).
  void set_frame_count(int64_t n);
  // Loads and checksum-verifies the requested sections of a listed chunk.
  ChunkData read(const ChunkEntry& entry, unsigned parts = kChunkAll) const;
  ChunkData read(ChunkKind kind, int64_t id, unsigned parts = kChunkAll) const;

 private:
  void write_manifest() const;
  std::string dir_;
  ChunkRunInfo info_;
  std::vector<ChunkEntry> entries_;
};

// One chunk file alone (what ChunkStore uses; also for tools and tests).
void write_chunk_file(const std::string& path, const ChunkData& chunk, PointStorage storage,
                      uint32_t* header_crc = nullptr);
ChunkData read_chunk_file(const std::string& path, unsigned parts = kChunkAll);

const char* chunk_kind_name(ChunkKind k);  // "chunk" | "loop"

}  // namespace ffvo::postopt
