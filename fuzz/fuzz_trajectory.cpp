// libFuzzer target: the KITTI, TUM and EuRoC trajectory readers (and the format guess) turn any
// input into a trajectory or an ffvo::Error. What a reader accepts must satisfy
// check_trajectory, and must survive a write + read round trip in its own format with the same
// number of poses and (to the written precision) the same values - a writer may never emit a
// file its reader rejects or reads differently.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "ffvo/postopt/trajectory_io.h"
#include "ffvo/runtime/error.h"
#include "fuzz_input_file.h"
#include "fuzz_scratch_dir.h"

namespace {

using ffvo::postopt::Trajectory;
using ffvo::postopt::TrajectoryFormat;

[[noreturn]] void fail(const char* what, TrajectoryFormat f) {
  std::fprintf(stderr, "fuzz_trajectory: %s (%s)\n", what, ffvo::postopt::trajectory_format_name(f));
  std::abort();
}

bool close(double a, double b, double abs_tol) {
  return std::fabs(a - b) <= abs_tol + 1e-12 * std::max(std::fabs(a), std::fabs(b));
}

void round_trip(const Trajectory& t, TrajectoryFormat f, const std::string& out) {
  try {
    ffvo::postopt::write_trajectory(out, t, f);
  } catch (const ffvo::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    fail("a trajectory the reader accepted cannot be written", f);
  }
  Trajectory u;
  try {
    u = ffvo::postopt::read_trajectory(out, f);
  } catch (const ffvo::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    fail("the reader rejects what the writer wrote", f);
  }
  if (u.size() != t.size() || u.timestamps.size() != t.timestamps.size())
    fail("round trip changed the number of poses or timestamps", f);
  for (size_t i = 0; i < t.size(); ++i) {
    // KITTI and the translations are written with %.17g (exact); rotations of TUM/EuRoC go
    // through a quaternion; TUM stamps are written to 1 ns, EuRoC stamps are integer ns.
    double rot_tol = f == TrajectoryFormat::kKitti ? 0 : 1e-9;
    for (int r = 0; r < 3; ++r) {
      if (!close(u.poses[i].translation()(r), t.poses[i].translation()(r), 0))
        fail("round trip changed a translation", f);
      for (int c = 0; c < 3; ++c)
        if (!close(u.poses[i].linear()(r, c), t.poses[i].linear()(r, c), rot_tol))
          fail("round trip changed a rotation", f);
    }
    if (!t.timestamps.empty() && !close(u.timestamps[i], t.timestamps[i], 1e-9))
      fail("round trip changed a timestamp", f);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static FuzzScratchDir scratch;
  if (!scratch.ok()) return 0;
  FuzzInputFile in(data, size);
  if (!in.ok()) return 0;
  try {
    (void)ffvo::postopt::guess_trajectory_format(in.path());
  } catch (const ffvo::Error&) {
  }
  for (auto f : {TrajectoryFormat::kKitti, TrajectoryFormat::kTum, TrajectoryFormat::kEuroc}) {
    Trajectory t;
    try {
      t = ffvo::postopt::read_trajectory(in.path(), f);
    } catch (const ffvo::Error&) {
      continue;  // the expected outcome for most inputs
    }
    if (t.size() == 0) fail("reader returned an empty trajectory", f);
    try {
      ffvo::postopt::check_trajectory(t, "fuzz");
    } catch (const ffvo::Error& e) {
      std::fprintf(stderr, "%s\n", e.what());
      fail("reader returned a trajectory that check_trajectory rejects", f);
    }
    round_trip(t, f, scratch.path() + "/round_trip.txt");
  }
  return 0;
}
