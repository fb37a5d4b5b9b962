// ffvo inspect: what is inside a weight blob (.ffvo) or a safetensors checkpoint - header,
// metadata (the model config pretty-printed) and the tensor table; --verify checks every
// tensor's crc32c; --json prints the same as one JSON document. --estimate adds the peak memory
// of running one chunk (model/memory_estimate.h), which tools/fleet declares for each task.
#include <chrono>
#include <cstdio>
#include <map>
#include <string>

#include "args.h"
#include "command.h"
#include "ffvo/model/config.h"
#include "ffvo/model/memory_estimate.h"
#include "ffvo/quant/safetensors.h"
#include "ffvo/runtime/blob.h"
#include "ffvo/runtime/crc32c.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"
#include "ffvo/runtime/thread_pool.h"

namespace ffvo::cli {
namespace {

std::string human_bytes(uint64_t n) {
  const char* unit[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = double(n);
  int u = 0;
  while (v >= 1024 && u < 4) {
    v /= 1024;
    ++u;
  }
  char b[32];
  std::snprintf(b, sizeof b, u ? "%.1f %s" : "%.0f %s", v, unit[u]);
  return b;
}

std::string hex32(uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "%08x", v);
  return b;
}

Json shape_json(const int64_t* dims, int ndim) {
  Json a = Json::array();
  for (int i = 0; i < ndim; ++i) a.push_back(dims[i]);
  return a;
}

// KV values that hold JSON text are shown as JSON; anything else as the string it is.
bool parse_json_value(const std::string& s, Json* out) {
  if (s.empty() || (s[0] != '{' && s[0] != '[')) return false;
  try {
    *out = Json::parse(s);
    return true;
  } catch (const Error&) {
    return false;
  }
}

void print_meta(const std::string& key, const std::string& value) {
  Json v;
  if (parse_json_value(value, &v)) {
    std::string pretty = v.dump(2), indented;
    for (char c : pretty) indented += c == '\n' ? std::string("\n    ") : std::string(1, c);
    std::printf("  %s:\n    %s\n", key.c_str(), indented.c_str());
  } else {
    std::printf("  %s: %s\n", key.c_str(), value.c_str());
  }
}

std::string quant_text(const Blob& b, const BlobTensor& t) {
  const BlobTensor* s = b.scale_of(t);
  if (!s) return "-";
  std::string q = "scale=" + s->name;
  if (t.group_size) q += " group=" + std::to_string(t.group_size);
  if (const BlobTensor* z = b.zero_point_of(t)) q += " zero=" + z->name;
  return q;
}

void print_table(const std::vector<std::vector<std::string>>& rows, const std::vector<bool>& right) {
  std::vector<size_t> w(rows[0].size(), 0);
  for (const auto& r : rows)
    for (size_t c = 0; c < r.size(); ++c) w[c] = std::max(w[c], r[c].size());
  for (const auto& r : rows) {
    std::string line = " ";
    for (size_t c = 0; c < r.size(); ++c) {
      std::string pad(w[c] - r[c].size(), ' ');
      line += " " + (right[c] ? pad + r[c] : (c + 1 == r.size() ? r[c] : r[c] + pad));
    }
    std::printf("%s\n", line.c_str());
  }
}

// What --estimate is asked about: chunk frames, source frame size, network input width.
struct EstimateRequest {
  bool on = false;
  int frames = 120, source_width = 1241, source_height = 376, width = 518;
};

Json estimate_json(const Blob& b, const std::string& path, const EstimateRequest& r) {
  const std::string* config = nullptr;
  for (const auto& kv : b.metadata())
    if (kv.first == "config") config = &kv.second;
  if (!config) throw Error(path + ": no \"config\" metadata to estimate memory from");
  model::ModelConfig cfg = model::parse_model_config(Json::parse(*config, path + ": config"), path);
  model::Size2 in = model::size_fixed_width(r.source_width, r.source_height, r.width);
  model::ChunkMemoryEstimate e = model::estimate_chunk_memory(cfg, b.header().file_size, r.frames, in);
  Json j = Json::object();
  j["chunk_frames"] = r.frames;
  j["source_size"] = std::to_string(r.source_width) + "x" + std::to_string(r.source_height);
  j["network_input"] = std::to_string(in.width) + "x" + std::to_string(in.height);
  j["weights_bytes"] = (unsigned long long)e.weights_bytes;
  j["arena_bytes"] = (unsigned long long)e.arena_bytes;
  j["chunk_io_bytes"] = (unsigned long long)e.chunk_io_bytes;
  j["peak_bytes"] = (unsigned long long)e.peak_bytes();
  return j;
}

int inspect_blob(const std::string& path, bool as_json, bool verify, const EstimateRequest& est) {
  Blob b(path);
  Json estimate = est.on ? estimate_json(b, path, est) : Json();
  double verify_s = -1;
  if (verify) {
    auto t0 = std::chrono::steady_clock::now();
    b.verify_all(&ThreadPool::global());  // throws naming the first corrupt tensor
    verify_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const BlobHeader& h = b.header();
  std::map<std::string, std::pair<int, uint64_t>> by_dtype;
  for (const BlobTensor& t : b.tensors()) {
    auto& d = by_dtype[std::string(dtype_name(t.dtype)) + (t.row_major() ? "" : " " + t.layout)];
    d.first++;
    d.second += t.size;
  }

  if (as_json) {
    Json j = Json::object();
    j["file"] = path;
    j["format"] = "ffvo";
    Json hj = Json::object();
    hj["version"] = h.version;
    hj["header_size"] = h.header_size;
    hj["flags"] = h.flags;
    hj["alignment"] = h.alignment;
    hj["file_size"] = h.file_size;
    hj["n_tensors"] = h.n_tensors;
    hj["n_kv"] = h.n_kv;
    hj["directory"] = Json::array();
    hj["directory"].push_back(h.dir_offset);
    hj["directory"].push_back(h.dir_size);
    hj["kv"] = Json::array();
    hj["kv"].push_back(h.kv_offset);
    hj["kv"].push_back(h.kv_size);
    hj["strings"] = Json::array();
    hj["strings"].push_back(h.strings_offset);
    hj["strings"].push_back(h.strings_size);
    hj["data"] = Json::array();
    hj["data"].push_back(h.data_offset);
    hj["data"].push_back(h.data_size);
    hj["header_crc32c"] = hex32(h.header_crc32c);
    hj["meta_crc32c"] = hex32(h.meta_crc32c);
    j["header"] = hj;
    Json meta = Json::object();
    for (const auto& kv : b.metadata()) {
      Json v;
      meta[kv.first] = parse_json_value(kv.second, &v) ? v : Json(kv.second);
    }
    j["metadata"] = meta;
    Json ts = Json::array();
    for (const BlobTensor& t : b.tensors()) {
      Json o = Json::object();
      o["name"] = t.name;
      o["dtype"] = dtype_name(t.dtype);
      o["layout"] = t.layout;
      o["shape"] = shape_json(t.dims, t.ndim);
      o["bytes"] = t.size;
      o["offset"] = t.offset;
      o["crc32c"] = hex32(t.crc32c);
      if (const BlobTensor* s = b.scale_of(t)) {
        o["scale"] = s->name;
        o["group_size"] = t.group_size;
        if (const BlobTensor* z = b.zero_point_of(t)) o["zero_point"] = z->name;
      }
      ts.push_back(std::move(o));
    }
    j["tensors"] = ts;
    j["verified"] = verify;
    if (verify) j["verify_seconds"] = verify_s;
    if (est.on) j["memory_estimate"] = estimate;
    std::printf("%s\n", j.dump(2).c_str());
    return kExitOk;
  }

  std::printf("file:      %s\n", path.c_str());
  std::printf("format:    FFVO blob, version %u (header %u B, alignment %u B, flags 0x%x)\n",
              h.version, h.header_size, h.alignment, h.flags);
  std::printf("size:      %llu bytes (%s), %u tensors, %u metadata keys\n",
              (unsigned long long)h.file_size, human_bytes(h.file_size).c_str(), h.n_tensors, h.n_kv);
  std::printf("sections:  directory @%llu +%llu, KV @%llu +%llu, strings @%llu +%llu, data @%llu +%llu\n",
              (unsigned long long)h.dir_offset, (unsigned long long)h.dir_size,
              (unsigned long long)h.kv_offset, (unsigned long long)h.kv_size,
              (unsigned long long)h.strings_offset, (unsigned long long)h.strings_size,
              (unsigned long long)h.data_offset, (unsigned long long)h.data_size);
  std::printf("checksums: header %s ok, metadata %s ok, tensor data %s\n",
              hex32(h.header_crc32c).c_str(), hex32(h.meta_crc32c).c_str(),
              verify ? ("all " + std::to_string(b.n_tensors()) + " ok (crc32c/" +
                        crc32c_impl_name() + ", " + std::to_string(verify_s) + " s)").c_str()
                     : "not checked (use --verify)");
  std::printf("by dtype: ");
  for (const auto& d : by_dtype)
    std::printf(" %s: %d (%s);", d.first.c_str(), d.second.first, human_bytes(d.second.second).c_str());
  std::printf("\n");
  if (est.on)
    std::printf("estimate:  one chunk of %d frames at %s (source %s): peak %s = weights %s + arena %s + "
                "chunk I/O %s\n",
                est.frames, estimate.get_string("network_input").c_str(),
                estimate.get_string("source_size").c_str(),
                human_bytes(uint64_t(estimate.get_number("peak_bytes"))).c_str(),
                human_bytes(uint64_t(estimate.get_number("weights_bytes"))).c_str(),
                human_bytes(uint64_t(estimate.get_number("arena_bytes"))).c_str(),
                human_bytes(uint64_t(estimate.get_number("chunk_io_bytes"))).c_str());
  std::printf("\nmetadata:\n");
  for (const auto& kv : b.metadata()) print_meta(kv.first, kv.second);
  std::printf("\ntensors:\n");
  std::vector<std::vector<std::string>> rows = {
      {"#", "name", "dtype", "layout", "shape", "bytes", "offset", "quant"}};
  for (size_t i = 0; i < b.n_tensors(); ++i) {
    const BlobTensor& t = b.tensor(i);
    rows.push_back({std::to_string(i), t.name, dtype_name(t.dtype), t.layout, t.shape_string(),
                    std::to_string(t.size), std::to_string(t.offset), quant_text(b, t)});
  }
  print_table(rows, {true, false, false, false, false, true, true, false});
  return kExitOk;
}

int inspect_safetensors(const std::string& path, bool as_json, bool verify) {
  quant::SafetensorsFile f(path, /*allow_other_dtypes=*/true);
  uint64_t total = 0;
  int unsupported = 0;
  for (const auto& t : f.tensors()) {
    total += t.size;
    unsupported += !t.supported;
  }
  if (as_json) {
    Json j = Json::object();
    j["file"] = path;
    j["format"] = "safetensors";
    j["file_size"] = f.file_size();
    j["header_size"] = f.header_size();
    Json meta = Json::object();
    for (const auto& kv : f.metadata()) {
      Json v;
      meta[kv.first] = parse_json_value(kv.second, &v) ? v : Json(kv.second);
    }
    j["metadata"] = meta;
    Json ts = Json::array();
    for (const auto& t : f.tensors()) {
      Json o = Json::object();
      o["name"] = t.name;
      o["dtype"] = t.dtype_name;
      o["supported"] = t.supported;
      Json shape = Json::array();
      for (int64_t d : t.shape) shape.push_back(d);
      o["shape"] = shape;
      o["bytes"] = t.size;
      o["offset"] = t.offset;
      ts.push_back(std::move(o));
    }
    j["tensors"] = ts;
    std::printf("%s\n", j.dump(2).c_str());
    return kExitOk;
  }
  std::printf("file:      %s\n", path.c_str());
  std::printf("format:    safetensors (JSON header %llu B)\n", (unsigned long long)f.header_size());
  std::printf("size:      %llu bytes (%s), %zu tensors, %s of tensor data\n",
              (unsigned long long)f.file_size(), human_bytes(f.file_size()).c_str(),
              f.tensors().size(), human_bytes(total).c_str());
  if (unsupported)
    std::printf("note:      %d tensors have dtypes ffvo does not read (only F32, F16, BF16)\n",
                unsupported);
  if (verify) std::printf("verify:    safetensors has no checksums; all offsets were checked\n");
  if (!f.metadata().empty()) {
    std::printf("\nmetadata:\n");
    for (const auto& kv : f.metadata()) print_meta(kv.first, kv.second);
  }
  std::printf("\ntensors:\n");
  std::vector<std::vector<std::string>> rows = {{"#", "name", "dtype", "shape", "bytes", "offset"}};
  for (size_t i = 0; i < f.tensors().size(); ++i) {
    const auto& t = f.tensors()[i];
    rows.push_back({std::to_string(i), t.name, t.dtype_name + (t.supported ? "" : " (unsupported)"),
                    t.shape_string(), std::to_string(t.size), std::to_string(t.offset)});
  }
  print_table(rows, {true, false, false, false, true, true});
  return kExitOk;
}

int cmd_inspect(int argc, char** argv) {
  Args a("ffvo inspect FILE [--json] [--verify] [--estimate [--frames T] [--source-size WxH] [--width W]]\n"
         "Shows the header, metadata (model config) and tensor table of a weight blob (.ffvo)\n"
         "or a .safetensors checkpoint.");
  a.flag("json", "print one JSON document instead of text");
  a.flag("verify", "check the crc32c of every tensor's data (.ffvo)");
  a.flag("estimate", "peak memory of running one chunk (.ffvo): weights + arena + chunk I/O");
  a.option("frames", "120", "--estimate: frames per chunk (ffvo run --chunk)");
  a.option("source-size", "1241x376", "--estimate: frame size of the input video, WxH");
  a.option("width", "518", "--estimate: network input width (ffvo run --width)");
  int code = 0;
  if (!a.parse(argc, argv, &code)) return code;
  EstimateRequest est;
  est.on = a.has("estimate");
  est.frames = a.i("frames");
  est.width = a.i("width");
  if (std::sscanf(a.str("source-size").c_str(), "%dx%d", &est.source_width, &est.source_height) != 2 ||
      est.source_width < 1 || est.source_height < 1)
    throw Error("--source-size: '" + a.str("source-size") + "' is not WxH");
  if (est.width < 14) throw Error("--width: " + a.str("width") + " is below one 14-pixel patch");
  if (a.positional().size() != 1) {
    std::fprintf(stderr, "ffvo inspect: need exactly one FILE\n%s", a.help_text().c_str());
    return kExitUsage;
  }
  const std::string path = a.positional()[0];
  bool is_st = quant::looks_like_safetensors(path) ||
               (path.size() > 12 && path.compare(path.size() - 12, 12, ".safetensors") == 0 &&
                !looks_like_blob(path));
  // Anything that is not clearly safetensors goes to the blob reader, whose errors say what
  // the file is not (missing, a directory, wrong magic, ...).
  if (is_st) {
    if (est.on) throw Error(path + ": --estimate needs a converted .ffvo blob, not safetensors");
    return inspect_safetensors(path, a.has("json"), a.has("verify"));
  }
  return inspect_blob(path, a.has("json"), a.has("verify"), est);
}

}  // namespace

FFVO_COMMAND(inspect, "header, metadata and tensor table of a .ffvo blob or .safetensors file",
             cmd_inspect);

}  // namespace ffvo::cli
