#include "depth_export.h"

#include <dirent.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "ffvo/model/image_io.h"
#include "ffvo/postopt/chunk_store.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"
#include "run_export.h"

namespace ffvo::exporter {

namespace {

bool exists(const std::string& p) { return path_exists(p); }

bool ends_with(const std::string& s, const char* suffix) {
  const size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

// Removes a depth folder this export wrote: only its own kinds of file, then the folder (a
// folder holding anything else is left as it is, and rmdir fails harmlessly).
void remove_depth_dir(const std::string& dir) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  std::vector<std::string> names;
  while (dirent* e = ::readdir(d)) {
    std::string n = e->d_name;
    if (ends_with(n, ".png") || ends_with(n, ".pfm") || n == "depth.json" || n == "ffvo_source.txt") names.push_back(n);
  }
  ::closedir(d);
  for (const auto& n : names) ::unlink((dir + "/" + n).c_str());
  ::rmdir(dir.c_str());
}

// PFM: "Pf" (one channel), width height, -1 (little-endian), rows from the bottom up.
std::string encode_pfm(int w, int h, const float* v) {
  std::string s = "Pf\n" + std::to_string(w) + " " + std::to_string(h) + "\n-1\n";
  const size_t head = s.size(), row = size_t(w) * sizeof(float);
  s.resize(head + row * size_t(h));
  for (int y = 0; y < h; ++y) std::memcpy(&s[head + row * size_t(h - 1 - y)], v + size_t(y) * size_t(w), row);
  return s;
}

std::string frame_file(size_t f, const char* suffix) {
  char b[32];
  std::snprintf(b, sizeof b, "%06zu%s", f, suffix);
  return b;
}

}  // namespace

DepthExportSummary write_depth_export(const std::string& run_dir, const std::string& out_dir) {
  RunFrames rf = read_run_frames(run_dir + "/run_frames.json");
  RunIntrinsics ri = read_run_intrinsics(run_dir + "/intrinsics.json");
  postopt::ChunkStore store = postopt::ChunkStore::open(run_dir + "/chunks");
  auto seq = store.entries_of(postopt::ChunkKind::kSequential);
  if (seq.size() != rf.chunk_to_world.size())
    throw file_error(run_dir + "/run_frames.json", "lists " + std::to_string(rf.chunk_to_world.size()) +
                                                       " chunk transforms but chunks/ has " + std::to_string(seq.size()));
  const std::string run_real = real_path(run_dir);
  check_export_target(run_dir, out_dir);
  const std::string final_dir = out_dir + "/depth", marker = "ffvo depth export of " + run_real + "\n";
  if (exists(final_dir)) {
    std::string found;
    if (FILE* f = std::fopen((final_dir + "/ffvo_source.txt").c_str(), "rb")) {
      char b[4096];
      found.assign(b, std::fread(b, 1, sizeof b, f));
      std::fclose(f);
    }
    if (found != marker)
      throw file_error(final_dir, "holds files that are not a depth export of " + run_real +
                                      " (ffvo_source.txt differs or is missing); remove it or choose another --out");
  }

  DepthExportSummary sum;
  sum.metric = rf.metric;
  sum.frames = rf.names.size();
  const int w = rf.net_width, h = rf.net_height;
  const size_t px = size_t(w) * size_t(h);
  const float conf_logit = float(std::log(rf.conf_threshold / (1.0 - rf.conf_threshold)));
  std::vector<size_t> home = frame_home_chunk(store, rf.names.size());
  std::vector<char> done(rf.names.size(), 0);

  make_dirs(out_dir);
  const std::string pid = std::to_string(::getpid());
  const std::string tmp = out_dir + "/.depth.tmp." + pid, old = out_dir + "/.depth.old." + pid;
  remove_depth_dir(tmp);
  make_dirs(tmp);
  size_t valid = 0;
  try {
    std::vector<float> depth(px), conf(px);
    std::vector<uint16_t> mm(px);
    for (size_t k = 0; k < seq.size(); ++k) {
      postopt::ChunkData c = store.read(*seq[k], postopt::kChunkPoints | postopt::kChunkConf);
      if (c.width != w || c.height != h)
        throw Error(store.dir() + ": chunk " + std::to_string(k) + " point maps are " + std::to_string(c.width) + "x" +
                    std::to_string(c.height) + ", run_frames.json says " + std::to_string(w) + "x" + std::to_string(h));
      const double s = rf.chunk_to_world[k].s;  // local metres-or-units -> world units
      for (size_t slot = 0; slot < c.n_frames(); ++slot) {
        const size_t f = size_t(c.frames[slot]);
        if (f >= home.size() || home[f] != k) continue;
        const float* pts = c.points.data() + slot * px * 3;
        const float* lg = c.conf_logits.data() + slot * px;
        for (size_t p = 0; p < px; ++p) {
          const float z = pts[3 * p + 2];
          conf[p] = 1.0f / (1.0f + std::exp(-lg[p]));
          const bool ok = std::isfinite(z) && z > 0 && lg[p] >= conf_logit;
          depth[p] = ok ? float(s * z) : 0.0f;
          if (rf.metric) {
            const double m = std::round(double(depth[p]) * 1000.0);
            mm[p] = (ok && m >= 1 && m <= 65535) ? uint16_t(m) : 0;
            if (!mm[p]) depth[p] = 0;
          }
          valid += depth[p] > 0;
        }
        if (rf.metric)
          model::write_png_grey16(tmp + "/" + frame_file(f, ".png"), w, h, mm.data());
        else
          write_file_atomic(tmp + "/" + frame_file(f, ".pfm"), encode_pfm(w, h, depth.data()));
        write_file_atomic(tmp + "/" + frame_file(f, "_conf.pfm"), encode_pfm(w, h, conf.data()));
        done[f] = 1;
      }
    }
    for (size_t f = 0; f < done.size(); ++f)
      if (!done[f]) throw file_error(run_dir + "/chunks", "no chunk holds frame " + std::to_string(f));

    // The camera at the depth resolution: the run's (given or estimated), rescaled from the input
    // frames (OpenCV convention on both sides).
    Json j = Json::object();
    j["format"] = rf.metric ? "png16_mm" : "pfm_f32";
    j["units"] = rf.metric ? "metres" : "run units (no metric scale)";
    j["depth_scale"] = rf.metric ? 0.001 : 1.0;
    j["invalid"] = 0;
    j["width"] = w;
    j["height"] = h;
    j["intrinsics"] = ri.used.width > 0 ? intrinsics_json(rescale(ri.used, w, h)) : Json();  // none: not estimated or given
    Json frames = Json::array();
    for (size_t f = 0; f < rf.names.size(); ++f) {
      Json e = Json::object();
      e["frame"] = int64_t(f);
      e["image"] = rf.names[f];
      e["depth"] = frame_file(f, rf.metric ? ".png" : ".pfm");
      e["confidence"] = frame_file(f, "_conf.pfm");
      frames.push_back(e);
    }
    j["frames"] = frames;
    write_file_atomic(tmp + "/depth.json", j.dump(2) + "\n");
    write_file_atomic(tmp + "/ffvo_source.txt", marker);
  } catch (...) {
    remove_depth_dir(tmp);
    throw;
  }
  const bool had_old = exists(final_dir);
  if (had_old && ::rename(final_dir.c_str(), old.c_str()) != 0) {
    remove_depth_dir(tmp);
    throw file_error(final_dir, "cannot move the earlier export aside");
  }
  if (::rename(tmp.c_str(), final_dir.c_str()) != 0) {
    if (had_old) ::rename(old.c_str(), final_dir.c_str());
    remove_depth_dir(tmp);
    throw file_error(final_dir, "cannot rename the new depth folder into place");
  }
  if (had_old) remove_depth_dir(old);
  sum.dir = final_dir;
  sum.valid_fraction = px && sum.frames ? double(valid) / double(px * sum.frames) : 0.0;
  return sum;
}

}  // namespace ffvo::exporter
