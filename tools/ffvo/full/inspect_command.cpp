#include "inspect_command.h"

#include <algorithm>
#include <cstdio>
#include <memory>

#include "ffvo/runtime/error.h"
#include "ffvo/viewer/palette.h"

namespace ffvo::cli {

void add_inspect_options(Args& a) {
  a.flag("inspect", "inspect the run folder given as argument: its chunks' aligned point maps")
      .option("chunks", "", "inspect: chunks to show, A:B (inclusive) or A,B,C (default: all)")
      .option("inspect-frames", "", "inspect: frames to show, A:B or A,B,C (default: all of the shown chunks)")
      .flag("worst", "inspect: show only the chunk pair with the worst sequential alignment, coloured by chunk");
}

namespace {

// GLFW key codes (stable across GLFW 3 releases; the window reports them as they are).
constexpr int GLFW_KEY_A = 65, GLFW_KEY_W = 87, GLFW_KEY_LEFT_BRACKET = 91, GLFW_KEY_RIGHT_BRACKET = 93,
              GLFW_KEY_PAGE_UP = 266, GLFW_KEY_PAGE_DOWN = 267;

void print_worst(const InspectSession& s, size_t k) {
  const ChunkAlignment& a = s.run.align[k];
  std::fprintf(stderr, "worst alignment: chunks %zu-%zu (rel_rmse %.4f, inliers %.1f%%, scale %.4f)\n", k - 1, k,
               a.rel_rmse, 100 * a.inlier_fraction, a.scale);
}

}  // namespace

std::unique_ptr<InspectSession> start_inspection(const Args& a, const std::string& run_dir) {
  auto s = std::make_unique<InspectSession>();
  s->run = open_run(run_dir);
  const size_t n_chunks = s->run.chunks.size();
  InspectSelection& sel = s->sel;
  if (!a.str("inspect-frames").empty())
    sel.frames = parse_index_set(a.str("inspect-frames"), s->run.poses.size(), "--inspect-frames");
  if (a.has("worst")) {
    if (!a.str("chunks").empty()) throw Error("--worst chooses the chunks itself; drop --chunks");
    const size_t k = worst_alignment(s->run);
    sel.chunks = {k - 1, k};
    sel.worst = (long long)k;
    print_worst(*s, k);
  } else if (!a.str("chunks").empty()) {
    sel.chunks = parse_index_set(a.str("chunks"), n_chunks, "--chunks");
  } else {
    for (size_t k = 0; k < n_chunks; ++k) sel.chunks.push_back(k);
  }
  s->chosen = sel.chunks;
  sel.conf_threshold = float(a.has("conf-threshold") ? a.f("conf-threshold") : s->run.frames.conf_threshold);
  if (!(sel.conf_threshold >= 0 && sel.conf_threshold < 1)) throw Error("--conf-threshold must be in [0, 1)");
  sel.edge_filter = !a.has("no-edge-filter");
  const long long budget = a.has("max-points") ? a.i("max-points") : 2000000;
  if (budget < 1) throw Error("--max-points must be positive when inspecting a run");
  sel.budget = size_t(budget);
  if (a.has("frame")) {
    if (a.i("frame") < 0 || size_t(a.i("frame")) >= s->run.poses.size())
      throw Error("--frame " + a.str("frame") + " is outside the run's frames 0.." +
                  std::to_string(s->run.poses.size() - 1));
    sel.image_frame = a.i("frame");
  }
  s->scene.build(s->run, sel);
  return s;
}

std::string describe_picture(const InspectSession& s, const viewer::Image& img) {
  const size_t n = s.run.chunks.size();
  std::vector<size_t> count(n + 2, 0);  // chunks, loop colour, highlight colour
  auto key = [](std::array<uint8_t, 3> c) { return (uint32_t(c[0]) << 16) | (uint32_t(c[1]) << 8) | c[2]; };
  std::vector<std::pair<uint32_t, size_t>> wanted;
  // Only the first kPaletteSize chunks have colours of their own; later ones share them.
  for (size_t k = 0; k < std::min(n, viewer::kPaletteSize); ++k) wanted.emplace_back(key(viewer::palette_colour(k)), k);
  wanted.emplace_back(key(kInspectLoopColour), n);
  wanted.emplace_back(key(kInspectHighlight), n + 1);
  for (size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
    const uint32_t c = (uint32_t(img.rgb[i]) << 16) | (uint32_t(img.rgb[i + 1]) << 8) | img.rgb[i + 2];
    for (const auto& w : wanted)
      if (w.first == c) ++count[w.second];
  }
  std::string out = "inspect picture:";
  for (size_t k = 0; k < std::min(n, viewer::kPaletteSize); ++k)
    out += " chunk " + std::to_string(k) + " " + std::to_string(count[k]) + " px,";
  out += " loop edges " + std::to_string(count[n]) + " px, frame highlight " + std::to_string(count[n + 1]) + " px";
  return out;
}

namespace {

// Builds the selection into a fresh scene and only then replaces the shown one: a damaged chunk
// met on the way leaves the window on what it showed (the arrays it draws stay alive).
bool show(InspectSession* s, const InspectSelection& next, viewer::Scene* scene, bool* changed) {
  try {
    InspectScene fresh;
    fresh.build(s->run, next);
    s->scene = std::move(fresh);
  } catch (const Error& e) {  // a GLFW callback must not throw; the window goes on
    std::fprintf(stderr, "ffvo view: %s\n", e.what());
    return true;
  }
  s->sel = next;
  *scene = s->scene.scene();
  *changed = true;
  return true;
}

}  // namespace

viewer::KeyHandler inspect_keys(InspectSession* s) {
  return [s](int key, viewer::Scene* scene, viewer::RenderOptions* opt, bool* changed) {
    InspectSelection next = s->sel;
    const size_t n = s->run.chunks.size();
    bool one = s->one;
    size_t current = s->one ? s->current : next.chunks.front();
    switch (key) {
      case GLFW_KEY_RIGHT_BRACKET:
      case GLFW_KEY_PAGE_DOWN:
        current = one ? (current + 1) % n : current;
        one = true;
        break;
      case GLFW_KEY_LEFT_BRACKET:
      case GLFW_KEY_PAGE_UP:
        current = one ? (current + n - 1) % n : current;
        one = true;
        break;
      case GLFW_KEY_A:
        one = !one;
        break;
      case GLFW_KEY_W: {
        size_t k = 0;
        try {
          k = worst_alignment(s->run);
        } catch (const Error& e) {
          std::fprintf(stderr, "ffvo view: %s\n", e.what());
          return true;
        }
        print_worst(*s, k);
        next.chunks = {k - 1, k};
        next.worst = (long long)k;
        next.image_frame = -1;
        next.frames.clear();
        opt->colour = viewer::ColourMode::kChunk;
        s->one = false;
        return show(s, next, scene, changed);
      }
      default:
        return false;
    }
    next.worst = -1;
    next.image_frame = -1;  // the middle frame of what is shown
    next.chunks = one ? std::vector<size_t>{current} : s->chosen;
    if (!next.frames.empty()) next.frames.clear();  // a frame subset need not meet another chunk
    std::fprintf(stderr, "showing chunk%s %s\n", next.chunks.size() == 1 ? "" : "s",
                 one ? std::to_string(current).c_str() : "as chosen");
    s->one = one;
    s->current = current;
    return show(s, next, scene, changed);
  };
}

}  // namespace ffvo::cli
