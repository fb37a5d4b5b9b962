// The command side of inspecting a run folder (`ffvo render RUN_DIR --inspect`, `ffvo view
// RUN_DIR`): its flags, the selection they make, and the window keys that change it.
#pragma once
#include <memory>
#include <string>

#include "args.h"
#include "ffvo/viewer/image.h"
#include "ffvo/viewer/window.h"
#include "inspect_scene.h"

namespace ffvo::cli {

struct InspectSession {
  RunInspection run;
  InspectSelection sel;
  std::vector<size_t> chosen;   // the chunks the flags chose ("all" in the window toggles back to them)
  bool one = false;             // window: one chunk at a time
  size_t current = 0;           // window: the chunk shown alone
  InspectScene scene;
  viewer::ColourMode colour = viewer::ColourMode::kChunk;
};

void add_inspect_options(Args& a);
// Opens the run, applies --chunks / --inspect-frames / --worst / --conf-threshold / --max-points
// and builds the first scene (printing the worst pair on stderr with --worst).
std::unique_ptr<InspectSession> start_inspection(const Args& a, const std::string& run_dir);
// What a rendered picture of the session shows, for the log and the tests: pixels of each of the
// run's chunks' palette colours, of the loop edges' and of the selected frame's highlight, e.g.
// "inspect picture: chunk 0 1234 px, chunk 1 0 px, loop edges 56 px, frame highlight 789 px".
std::string describe_picture(const InspectSession& s, const viewer::Image& img);
// [ ] previous / next chunk (shown alone), A all / one, W the worst pair.
viewer::KeyHandler inspect_keys(InspectSession* s);

}  // namespace ffvo::cli
