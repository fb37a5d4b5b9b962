// `ffvo map lod INPUT`: the level-of-detail octree of a point cloud (ffvo/map/lod_octree.h),
// the folder `ffvo render --lod` and `ffvo view --lod` draw under a point budget. A binary PLY
// is streamed (a cloud far larger than memory builds in bounded memory); PCD and ASCII PLY are
// read whole through Open3D.
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "args.h"
#include "command.h"
#include "ffvo/map/cloud_io.h"
#include "ffvo/map/lod_cloud.h"
#include "ffvo/map/lod_octree.h"
#include "ffvo/runtime/process_stats.h"
#include "ffvo/runtime/error.h"
#include "progress.h"

namespace ffvo::cli {
namespace {

const char* kUsage =
    "usage: ffvo map lod INPUT [--out DIR] [--grid N] [--leaf-points N] [--memory-points N]\n\n"
    "Builds a level-of-detail octree of a point cloud: a folder (lod.json, hierarchy.bin,\n"
    "points.bin) whose nodes each keep an even sample of their cube, read on demand by\n"
    "`ffvo render --lod DIR` and `ffvo view --lod DIR`. INPUT is a .ply or .pcd, or a run folder\n"
    "(its map.ply). DIR defaults to RUN_DIR/lod, or the file's name without extension + .lod.\n"
    "An existing LOD folder at DIR is replaced whole; anything else there is refused.\n\n"
    "examples:\n"
    "  ffvo map lod out/seq00               # out/seq00/lod from out/seq00/map.ply\n"
    "  ffvo map lod big.ply --out big.lod --memory-points 8000000";


std::string lower_ext(const std::string& p) {
  const size_t dot = p.find_last_of('.'), slash = p.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = p.substr(dot);
  for (char& c : e) c = char(std::tolower((unsigned char)c));
  return e;
}

int positive_flag(const Args& a, const char* name) {
  const int v = a.i(name);
  if (v < 1) throw Error(std::string("--") + name + " must be at least 1, got " + std::to_string(v));
  return v;
}

int cmd_map(int argc, char** argv) {
  Args a(kUsage);
  a.option("out", "", "output LOD folder (default: RUN_DIR/lod, or INPUT without extension + .lod)")
      .option("grid", "128", "sample lattice per node edge: a node keeps at most one point per cell")
      .option("leaf-points", "50000", "a node with more points below it splits")
      .option("memory-points", "4000000", "points built in memory at once (about 32 bytes each)")
      .option("temp-dir", "", "spill files (default: next to the output folder)")
      .flag("quiet", "no info messages");
  int code = 0;
  if (!a.parse(argc, argv, &code)) return code;
  if (a.positional().size() != 2 || a.positional()[0] != "lod") {
    std::fprintf(stderr, "error: need `lod INPUT`\n\n%s", a.help_text().c_str());
    return kExitUsage;
  }
  set_log_level(a.has("quiet") ? LogLevel::Quiet : LogLevel::Info);
  std::string input = a.positional()[1];
  while (input.size() > 1 && input.back() == '/') input.pop_back();
  std::string out = a.str("out");
  std::string cloud_path = input;
  std::error_code ec;  // a path that cannot be checked counts as missing
  if (std::filesystem::is_directory(input, ec)) {
    cloud_path = input + "/map.ply";
    if (!std::filesystem::is_regular_file(cloud_path, ec))
      throw file_error(input, "a folder without map.ply (give a run folder of `ffvo run`, or a .ply / .pcd)");
    if (out.empty()) out = input + "/lod";
  } else {
    if (!std::filesystem::is_regular_file(input, ec)) throw file_error(input, "no such file or folder");
    const std::string ext = lower_ext(input);
    if (ext != ".ply" && ext != ".pcd")
      throw file_error(input, "not a .ply or .pcd file (or a run folder)");
    if (out.empty()) out = input.substr(0, input.size() - ext.size()) + ".lod";
  }
  map::LodBuildOptions opt;
  opt.grid = uint32_t(positive_flag(a, "grid"));
  opt.leaf_points = uint32_t(positive_flag(a, "leaf-points"));
  opt.memory_points = size_t(positive_flag(a, "memory-points"));
  opt.temp_dir = a.str("temp-dir");

  const auto t0 = std::chrono::steady_clock::now();
  map::LodBuilder builder(out, opt);
  const bool streamed = lower_ext(cloud_path) == ".ply" && map::is_binary_le_ply(cloud_path);
  if (streamed) {
    map::add_ply_streaming(builder, cloud_path);
  } else {
    map::add_cloud(builder, map::read_cloud(cloud_path), cloud_path);
  }
  const map::LodBuildStats st = builder.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  log_info("lod: %s -> %s (%s)", cloud_path.c_str(), out.c_str(), streamed ? "streamed" : "read whole");
  log_info("lod: %llu points, %llu nodes, %u levels, %.1f MiB on disk", (unsigned long long)st.points,
           (unsigned long long)st.nodes, st.levels, double(st.bytes) / (1024.0 * 1024.0));
  log_info("lod: %.2f s (read + spill %.2f s, build %.2f s), peak RSS %.0f MiB", wall, wall - st.build_s,
           st.build_s, peak_rss_mib());
  return kExitOk;
}

}  // namespace
}  // namespace ffvo::cli

FFVO_COMMAND(map, "point-map tools: a level-of-detail octree of a cloud (map lod MAP.ply|RUN_DIR)", ffvo::cli::cmd_map);
