// libFuzzer target: the JSON schema readers that turn files into structs, each input tried by both.
//  1. chunks/manifest.json, as `ffvo postopt DIR` and `ffvo run --resume` read it
//     (postopt::ChunkStore::open, then read() of every listed chunk, then create(resume) with
//     the run info it gave). The folder holds four real chunk files written once per process by
//     ChunkStore::put; a manifest that opens must list files of the recorded sizes, entries_of()
//     must be sorted by id, and a resume with the manifest's own run info must keep its entries.
//  2. The model config (model::parse_model_config: the blob's "config" that `ffvo inspect`, the
//     model loader and `ffvo convert --config` read). A config that parses must write back
//     (model_config_json) with every given key's value unchanged - a value the struct cannot hold
//     must be an Error, not a silently different network - serialize (no infinity) and parse
//     back to the same JSON.
// FFVO_FUZZ_WRITE_SEED=DIR copies the folder's manifest.json and chunk files to DIR (seeds for
// this target and fuzz_chunk_file).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "ffvo/model/config.h"
#include "ffvo/postopt/chunk_store.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"
#include "fuzz_scratch_dir.h"

namespace {

namespace pp = ffvo::postopt;

pp::ChunkData tiny_chunk(pp::ChunkKind kind, int64_t id, std::vector<int64_t> frames) {
  pp::ChunkData c;
  c.kind = kind;
  c.id = id;
  c.frames = std::move(frames);
  c.height = 2;
  c.width = 3;
  c.feature_dim = 4;
  const size_t n = c.frames.size();
  for (size_t i = 0; i < n; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.0, 0.0, 0.5 * double(c.frames[i]));
    c.poses.push_back(T);
  }
  for (size_t i = 0; i < n * c.pixels() * 3; ++i) c.points.push_back(1.0f + 0.25f * float(i % 7));
  c.conf_logits.assign(n * c.pixels(), 0.5f);
  c.colors.assign(n * c.pixels() * 3, 200);
  for (size_t i = 0; i < n * 4; ++i) c.features.push_back(float(i % 5) - 2.0f);
  return c;
}

// Once per process: a store of 8 frames, chunks of 4 with overlap 2, and one loop chunk.
std::string make_store(const std::string& scratch) {
  const std::string dir = scratch + "/chunks";
  pp::ChunkRunInfo info;
  info.n_frames = 8;
  info.chunk_size = 4;
  info.overlap = 2;
  info.source = "fuzz frames";
  info.model = "fuzz model";
  pp::ChunkStore s = pp::ChunkStore::create(dir, info);
  s.put(tiny_chunk(pp::ChunkKind::kSequential, 0, {0, 1, 2, 3}));
  s.put(tiny_chunk(pp::ChunkKind::kSequential, 1, {2, 3, 4, 5}));
  s.put(tiny_chunk(pp::ChunkKind::kSequential, 2, {4, 5, 6, 7}));
  s.put(tiny_chunk(pp::ChunkKind::kLoop, 0, {0, 7}));
  if (const char* seed = std::getenv("FFVO_FUZZ_WRITE_SEED")) {
    for (const char* f : {"manifest.json", "chunk_000000.ffc", "chunk_000001.ffc", "chunk_000002.ffc",
                          "loop_000000.ffc"}) {
      std::ifstream in(dir + "/" + f, std::ios::binary);
      std::stringstream ss;
      ss << in.rdbuf();
      ffvo::make_dirs(seed);
      ffvo::write_file_atomic(std::string(seed) + "/" + f, ss.str());
    }
  }
  return dir;
}

void check_store(const std::string& dir, const std::string& text) {
  ffvo::write_file_atomic(dir + "/manifest.json", text);
  pp::ChunkStore s;
  try {
    s = pp::ChunkStore::open(dir);
  } catch (const ffvo::Error&) {
    return;
  }
  for (pp::ChunkKind k : {pp::ChunkKind::kSequential, pp::ChunkKind::kLoop}) {
    auto list = s.entries_of(k);
    for (size_t i = 1; i < list.size(); ++i)
      if (list[i - 1]->id > list[i]->id) std::abort();
    for (const auto* e : list)
      if (!s.find(k, e->id) || s.find(k, e->id)->kind != k) std::abort();
  }
  for (const auto& e : s.entries()) {
    try {
      pp::ChunkData c = s.read(e, pp::kChunkMeta);
      if (c.frames != e.frames || c.id != e.id || c.kind != e.kind) std::abort();
    } catch (const ffvo::Error&) {
    }
  }
  try {
    pp::ChunkStore again = pp::ChunkStore::create(dir, s.info(), true);
    if (again.entries().size() != s.entries().size()) std::abort();
  } catch (const ffvo::Error&) {
    // run info the writer would refuse (non-positive frames, overlap >= chunk size)
  }
}

// The value a key has after parse + write back must be the one the input gave.
bool same_value(const ffvo::Json& given, const ffvo::Json& back) {
  if (back.is_integer()) return given.as_int() == back.as_int();
  return float(given.as_number()) == float(back.as_number());
}

void check_model_config(const ffvo::Json& j) {
  ffvo::model::ModelConfig cfg;
  try {
    cfg = ffvo::model::parse_model_config(j, "fuzz");
  } catch (const ffvo::Error&) {
    return;
  }
  const ffvo::Json back = ffvo::model::model_config_json(cfg);
  (void)back.dump();  // what `ffvo convert` writes into the blob: must not hold inf / NaN
  for (const auto& kv : j.as_object()) {
    const ffvo::Json* b = back.find(kv.first);
    if (!b || !same_value(kv.second, *b)) {
      std::fprintf(stderr, "fuzz_manifest: model config key '%s': %s was accepted but reads back as %s\n",
                   kv.first.c_str(), kv.second.dump().c_str(), b ? b->dump().c_str() : "nothing");
      std::abort();
    }
  }
  if (ffvo::model::model_config_json(ffvo::model::parse_model_config(back, "fuzz round trip")) != back)
    std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static FuzzScratchDir scratch;
  static std::string dir;
  if (!scratch.ok()) return 0;
  if (dir.empty()) dir = make_store(scratch.path());
  const std::string text(reinterpret_cast<const char*>(data), size);
  check_store(dir, text);
  ffvo::Json j;
  try {
    j = ffvo::Json::parse(text, "fuzz");
  } catch (const ffvo::Error&) {
    return 0;
  }
  check_model_config(j);
  return 0;
}
