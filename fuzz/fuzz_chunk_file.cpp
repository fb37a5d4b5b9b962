// libFuzzer target: the chunk file reader (postopt::read_chunk_file, the `.ffc` files of a run's
// chunks/ folder that `ffvo postopt` and `ffvo run --resume` read back). Any input must give a
// chunk that passes ChunkData::validate or an ffvo::Error. Each input is tried as given and with
// its checksums recomputed (the header CRC, and every section's CRC written back into the JSON
// header), so that mutations reach the section checks instead of stopping at a CRC. A chunk that
// reads must read the same with fewer parts requested, and must survive write + read (as f32)
// with every value bitwise equal.
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "ffvo/postopt/chunk_store.h"
#include "ffvo/runtime/crc32c.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"
#include "fuzz_input_file.h"
#include "fuzz_scratch_dir.h"

namespace {

namespace pp = ffvo::postopt;
constexpr size_t kPreamble = 16;

uint32_t get32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
void put32(uint8_t* p, uint32_t v) { std::memcpy(p, &v, 4); }

// Recomputes the section CRCs into the header (when the re-written header still fits before the
// first section) and then the header CRC.
void fix_checksums(std::vector<uint8_t>& b) {
  if (b.size() < kPreamble) return;
  uint32_t hlen = get32(&b[8]);
  if (hlen > b.size() - kPreamble) return;
  try {
    ffvo::Json hdr = ffvo::Json::parse(reinterpret_cast<const char*>(&b[kPreamble]), hlen, "fuzz");
    uint64_t first = b.size();
    for (ffvo::Json& s : hdr["sections"].as_array()) {
      uint64_t off = uint64_t(s.get_int("offset")), n = uint64_t(s.get_int("bytes"));
      if (off > b.size() || n > b.size() - off) continue;
      s["crc32c"] = (unsigned long long)ffvo::crc32c(&b[off], n);
      if (off < first) first = off;
    }
    std::string text = hdr.dump();
    if (kPreamble + text.size() <= first) {
      std::memcpy(&b[kPreamble], text.data(), text.size());
      hlen = uint32_t(text.size());
      put32(&b[8], hlen);
    }
  } catch (const ffvo::Error&) {
    // not a header this can edit: fix the header CRC only
  }
  put32(&b[12], ffvo::crc32c(&b[kPreamble], hlen));
}

bool same_bits(const void* a, const void* b, size_t n) { return n == 0 || std::memcmp(a, b, n) == 0; }

template <class T>
bool same_vec(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && same_bits(a.data(), b.data(), a.size() * sizeof(T));
}

bool same_chunk(const pp::ChunkData& a, const pp::ChunkData& b, bool bulk) {
  if (a.kind != b.kind || a.id != b.id || a.frames != b.frames || a.height != b.height ||
      a.width != b.width || a.feature_dim != b.feature_dim || !same_vec(a.features, b.features) ||
      a.poses.size() != b.poses.size())
    return false;
  for (size_t i = 0; i < a.poses.size(); ++i)
    if (!same_bits(a.poses[i].matrix().data(), b.poses[i].matrix().data(), 16 * sizeof(double))) return false;
  return !bulk || (same_vec(a.points, b.points) && same_vec(a.conf_logits, b.conf_logits) &&
                   same_vec(a.colors, b.colors));
}

void read_and_check(const std::vector<uint8_t>& bytes, const std::string& scratch) {
  FuzzInputFile in(bytes.data(), bytes.size());
  if (!in.ok()) return;
  pp::ChunkData c;
  try {
    c = pp::read_chunk_file(in.path(), pp::kChunkAll);
  } catch (const ffvo::Error&) {
    return;  // the expected outcome for damaged input
  }
  pp::ChunkData meta = pp::read_chunk_file(in.path(), pp::kChunkMeta);  // must not throw
  if (!same_chunk(c, meta, false) || !meta.points.empty()) std::abort();
  const std::string out = scratch + "/round_trip.ffc";
  pp::write_chunk_file(out, c, pp::PointStorage::kF32);
  if (!same_chunk(c, pp::read_chunk_file(out, pp::kChunkAll), true)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static FuzzScratchDir scratch;
  if (!scratch.ok()) return 0;
  std::vector<uint8_t> b(data, data + size);
  read_and_check(b, scratch.path());
  fix_checksums(b);
  read_and_check(b, scratch.path());
  return 0;
}
