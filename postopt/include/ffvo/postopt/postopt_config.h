// The back end's tunables as name/default/help triples, shared by every front end (`ffvo postopt`,
// `ffvo simulate`, the CLI integrator's run command), and the files a run writes.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "ffvo/postopt/post_optimizer.h"

namespace ffvo::postopt {

struct FlagSpec {
  const char* name;
  const char* def;
  const char* help;
};
const std::vector<FlagSpec>& postopt_flags();

// `get(name)` returns the flag's value as text (its default when not given). Throws ffvo::Error
// naming the flag on a malformed or out-of-range value.
PostoptOptions postopt_options_from(const std::function<std::string(const std::string&)>& get);
// Every flag at its default: what `ffvo run` and `ffvo postopt` use when given none.
PostoptOptions default_postopt_options();

// DIR/poses_kitti.txt (camera-to-world, one frame per line), DIR/chunk_sim3.json (per chunk the
// Sim(3) from its gauge to the world: what map/ applies to that chunk's point maps), and
// DIR/report.json. Everything through ffvo::AtomicFile.
void write_postopt_outputs(const std::string& dir, const Trajectory& poses, const PostoptReport& report,
                           const std::vector<Sim3>* chunk_to_world);

}  // namespace ffvo::postopt
