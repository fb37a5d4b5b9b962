// libFuzzer target: the point-cloud input of `ffvo render --cloud` / `ffvo view --cloud`
// (map::read_cloud: the project's PLY header pre-check, Open3D's PLY / PCD reader, then the
// project's conversion of Open3D's tensors into a map::Cloud and check_cloud). An input starting
// with "ply" is read as a .ply, any other as a .pcd. Any input must give a cloud that passes
// check_cloud or an ffvo::Error. A cloud that reads must write (map::write_cloud, binary PLY)
// and read back with the same positions, colours, confidences and frames.
// Open3D is the system's library, not instrumented: the fuzzer gets coverage from our code only
// and ASan sees Open3D's heap (allocations and our reads of its tensors), not its own accesses.
#include <open3d/utility/Logging.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "ffvo/map/cloud_io.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"
#include "fuzz_scratch_dir.h"

namespace {

bool same_cloud(const ffvo::map::Cloud& a, const ffvo::map::Cloud& b) {
  auto same = [](const auto& x, const auto& y) {
    return x.size() == y.size() && (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0);
  };
  return same(a.positions, b.positions) && same(a.colors, b.colors) && same(a.confidence, b.confidence) &&
         same(a.frame, b.frame);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Open3D logs every rejected file as a warning; at tens of executions per second that is
  // most of the time spent.
  open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static FuzzScratchDir scratch;
  if (!scratch.ok()) return 0;
  const bool ply = size >= 3 && std::memcmp(data, "ply", 3) == 0;
  const std::string in = scratch.path() + (ply ? "/in.ply" : "/in.pcd");
  ffvo::write_file_atomic(in, data, size);
  ffvo::map::Cloud c;
  try {
    c = ffvo::map::read_cloud(in);
  } catch (const ffvo::Error&) {
    return 0;
  }
  const std::string out = scratch.path() + "/out.ply";
  ffvo::map::write_cloud(out, c);
  if (!same_cloud(c, ffvo::map::read_cloud(out))) std::abort();
  return 0;
}
