// The chunk folder: manifest.json lists what is committed; chunk files are written before the
// manifest names them, so a crash between the two leaves an ignored, unlisted file.
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>

#include "ffvo/postopt/chunk_store.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"

namespace ffvo::postopt {
namespace {

std::string manifest_path(const std::string& dir) { return dir + "/manifest.json"; }

std::string file_name(ChunkKind kind, int64_t id) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%06lld.ffc", chunk_kind_name(kind), (long long)id);
  return buf;
}

bool file_size(const std::string& path, uint64_t* size) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  *size = uint64_t(st.st_size);
  return true;
}

bool same_info(const ChunkRunInfo& a, const ChunkRunInfo& b) {
  return a.n_frames == b.n_frames && a.chunk_size == b.chunk_size && a.overlap == b.overlap &&
         a.source == b.source && a.model == b.model;
}

// chunk_size and overlap are ints in the run info: 4294967308 must not be read as 12 (and then
// match a run with chunks of 12 on --resume).
int manifest_int(const Json& m, const char* key) {
  const int64_t v = m.get_int(key);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    throw Error(std::string("key '") + key + "': " + std::to_string(v) + " is out of range");
  return int(v);
}

void load_manifest(const std::string& dir, ChunkRunInfo* info, std::vector<ChunkEntry>* entries) {
  std::string mp = manifest_path(dir);
  std::ifstream in(mp, std::ios::binary);
  if (!in) throw file_error(mp, "cannot open chunk manifest (not a chunk folder?)");
  std::stringstream ss;
  ss << in.rdbuf();
  Json m = Json::parse(ss.str(), mp);
  try {
    if (m.get_string("format") != "ffvo-chunks" || m.get_int("version") != 1)
      throw Error("unsupported manifest format or version");
    info->n_frames = m.get_int("n_frames");
    info->chunk_size = manifest_int(m, "chunk_size");
    info->overlap = manifest_int(m, "overlap");
    info->source = m.get_string("source");
    info->model = m.get_string("model");
    for (const Json& e : m.at("chunks").as_array()) {
      ChunkEntry ce;
      std::string kind = e.get_string("kind");
      if (kind != "chunk" && kind != "loop") throw Error("unknown chunk kind '" + kind + "'");
      ce.kind = kind == "loop" ? ChunkKind::kLoop : ChunkKind::kSequential;
      ce.id = e.get_int("id");
      ce.file = e.get_string("file");
      const int64_t bytes = e.get_int("bytes"), crc = e.get_int("header_crc32c");
      if (bytes < 0 || crc < 0 || crc > int64_t(UINT32_MAX))
        throw Error("chunk entry " + std::to_string(entries->size()) + ": bytes or header_crc32c out of range");
      ce.bytes = uint64_t(bytes);
      ce.header_crc = uint32_t(crc);
      for (const Json& f : e.at("frames").as_array()) ce.frames.push_back(f.as_int());
      if (ce.file.find('/') != std::string::npos || ce.file.empty())
        throw Error("chunk file name '" + ce.file + "' must be a plain name in the folder");
      entries->push_back(ce);
    }
  } catch (const Error& e) {
    throw file_error(mp, e.what());
  }
}

}  // namespace

ChunkStore ChunkStore::create(const std::string& dir, const ChunkRunInfo& info, bool resume) {
  if (info.n_frames <= 0) throw Error(dir + ": chunk store needs a positive frame count");
  if (info.chunk_size <= 0 || info.overlap < 0 || info.overlap >= info.chunk_size)
    throw Error(dir + ": chunk size " + std::to_string(info.chunk_size) + " / overlap " +
                std::to_string(info.overlap) + " invalid (need 0 <= overlap < size)");
  make_dirs(dir);
  remove_stale_temporaries(dir);  // a killed run's half-written chunk file
  ChunkStore s;
  s.dir_ = dir;
  s.info_ = info;
  uint64_t sz;
  if (resume && file_size(manifest_path(dir), &sz)) {
    ChunkStore old = open(dir);
    if (!same_info(old.info_, info))
      throw file_error(manifest_path(dir), "existing run differs (frames, chunk size, overlap, "
                                           "source or model); use a new folder");
    return old;
  }
  s.write_manifest();
  return s;
}

ChunkStore ChunkStore::open(const std::string& dir) {
  ChunkStore s;
  s.dir_ = dir;
  load_manifest(dir, &s.info_, &s.entries_);
  for (const ChunkEntry& e : s.entries_) {
    std::string p = dir + "/" + e.file;
    uint64_t sz = 0;
    if (!file_size(p, &sz)) throw file_error(p, "listed in manifest.json but missing");
    if (sz != e.bytes)
      throw file_error(p, "size " + std::to_string(sz) + " bytes differs from the manifest's " +
                              std::to_string(e.bytes) + " (truncated or replaced)");
  }
  return s;
}

std::vector<const ChunkEntry*> ChunkStore::entries_of(ChunkKind kind) const {
  std::vector<const ChunkEntry*> out;
  for (const auto& e : entries_)
    if (e.kind == kind) out.push_back(&e);
  std::sort(out.begin(), out.end(), [](const ChunkEntry* a, const ChunkEntry* b) { return a->id < b->id; });
  return out;
}

const ChunkEntry* ChunkStore::find(ChunkKind kind, int64_t id) const {
  for (const auto& e : entries_)
    if (e.kind == kind && e.id == id) return &e;
  return nullptr;
}

void ChunkStore::put(const ChunkData& chunk, PointStorage storage) {
  ChunkEntry e;
  e.kind = chunk.kind;
  e.id = chunk.id;
  e.file = file_name(chunk.kind, chunk.id);
  e.frames = chunk.frames;
  for (int64_t f : chunk.frames)
    if (f >= info_.n_frames)
      throw Error(dir_ + "/" + e.file + ": frame " + std::to_string(f) + " beyond the run's " +
                  std::to_string(info_.n_frames) + " frames");
  std::string path = dir_ + "/" + e.file;
  write_chunk_file(path, chunk, storage, &e.header_crc);
  if (!file_size(path, &e.bytes)) throw file_error(path, "vanished after writing");
  auto it = std::find_if(entries_.begin(), entries_.end(),
                         [&](const ChunkEntry& x) { return x.kind == e.kind && x.id == e.id; });
  if (it != entries_.end()) *it = e;
  else entries_.push_back(e);
  write_manifest();
}

void ChunkStore::set_frame_count(int64_t n) {
  for (const ChunkEntry& e : entries_)
    if (!e.frames.empty() && e.frames.back() >= n)
      throw Error(dir_ + ": frame count " + std::to_string(n) + " below frame " + std::to_string(e.frames.back()) +
                  " of " + e.file);
  if (n <= 0) throw Error(dir_ + ": chunk store needs a positive frame count");
  if (n == info_.n_frames) return;
  info_.n_frames = n;
  write_manifest();
}

ChunkData ChunkStore::read(const ChunkEntry& entry, unsigned parts) const {
  std::string path = dir_ + "/" + entry.file;
  ChunkData c = read_chunk_file(path, parts);
  if (c.kind != entry.kind || c.id != entry.id || c.frames != entry.frames)
    throw file_error(path, "contents differ from its manifest entry (kind, id or frames)");
  return c;
}

ChunkData ChunkStore::read(ChunkKind kind, int64_t id, unsigned parts) const {
  const ChunkEntry* e = find(kind, id);
  if (!e) throw file_error(manifest_path(dir_), std::string("no ") + chunk_kind_name(kind) + " " +
                                                    std::to_string(id) + " listed");
  return read(*e, parts);
}

void ChunkStore::write_manifest() const {
  Json m = Json::object();
  m["format"] = "ffvo-chunks";
  m["version"] = 1;
  m["n_frames"] = (long long)info_.n_frames;
  m["chunk_size"] = info_.chunk_size;
  m["overlap"] = info_.overlap;
  m["source"] = info_.source;
  m["model"] = info_.model;
  Json list = Json::array();
  for (const auto& e : entries_) {
    Json j = Json::object();
    j["kind"] = chunk_kind_name(e.kind);
    j["id"] = (long long)e.id;
    j["file"] = e.file;
    j["bytes"] = (unsigned long long)e.bytes;
    j["header_crc32c"] = (unsigned long long)e.header_crc;
    Json fr = Json::array();
    for (int64_t f : e.frames) fr.push_back((long long)f);
    j["frames"] = fr;
    list.push_back(j);
  }
  m["chunks"] = list;
  write_file_atomic(manifest_path(dir_), m.dump(1) + "\n");
}

}  // namespace ffvo::postopt
