// ffvo compare: runs a weight blob on the input frames stored in a PyTorch reference dump
// (tools/reference/run_reference.py, make_golden.py) and reports the error of every output and,
// when the dump has them, of every stage. It is how a converted checkpoint (the released pi3
// one, a trained one, a random full-size one) is shown to compute what the reference computes;
// the exit status says whether every compared tensor is within --tol.
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "args.h"
#include "command.h"
#include "ffvo/model/model.h"
#include "ffvo/model/stage_capture.h"
#include "ffvo/quant/safetensors.h"
#include "ffvo/quant/sensitivity.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"

namespace ffvo::cli {
namespace {

std::vector<float> flatten(const std::vector<model::Pose>& poses) {
  std::vector<float> v;
  for (const auto& p : poses) v.insert(v.end(), p.begin(), p.end());
  return v;
}

struct Row {
  std::string name, kind;  // kind: output | stage
  quant::ErrorStats e;
  bool ok = false;
};

int cmd_compare(int argc, char** argv) {
  Args a("ffvo compare MODEL.ffvo REFERENCE.safetensors [options]\n"
         "Runs the blob on the reference dump's input frames (tensor `imgs`, (1, T, 3, H, W)) and\n"
         "compares local_points, points, conf, camera_poses (pi3's head) and ffvo_poses, and with\n"
         "--stages every stage the dump holds. Exit status 1 when any error exceeds --tol.\n\n"
         "examples:\n"
         "  /usr/bin/python3 tools/reference/run_reference.py --model ckpt.safetensors \\\n"
         "      --images seq/image_2 --frames 4 --size 224x70 --out ref.safetensors --stages\n"
         "  ffvo convert ckpt.safetensors --out m.ffvo --precision f32\n"
         "  ffvo compare m.ffvo ref.safetensors --stages");
  a.option("frames", "", "take `imgs` from this safetensors file instead (e.g. tests/data/golden)")
      .option("tol", "1e-4", "largest allowed max|ffvo - ref| / max|ref| per tensor")
      .flag("stages", "also compare every stage the dump holds")
      .option("threads", "0", "worker threads (0: all cores)")
      .option("json", "", "write the table as JSON to this file")
      .flag("quiet", "print only failures and the summary line");
  int code;
  if (!a.parse(argc, argv, &code)) return code;
  if (a.positional().size() != 2) {
    std::fprintf(stderr, "ffvo compare: expected MODEL.ffvo REFERENCE.safetensors\n%s",
                 a.help_text().c_str());
    return kExitUsage;
  }
  const std::string blob = a.positional()[0], ref_path = a.positional()[1];
  const double tol = a.f("tol");

  quant::SafetensorsFile ref(ref_path);
  const std::string frames_path = a.str("frames").empty() ? ref_path : a.str("frames");
  quant::SafetensorsFile frames(frames_path);
  const auto& it = frames.get("imgs");
  if (it.shape.size() != 5 || it.shape[0] != 1 || it.shape[2] != 3)
    throw file_error(frames_path, "tensor imgs: expected shape (1, T, 3, H, W)");
  const int t = int(it.shape[1]), h = int(it.shape[3]), w = int(it.shape[4]);
  std::vector<float> imgs = frames.read_f32("imgs");

  model::ModelOptions mo;
  mo.threads = a.i("threads");
  model::Model net(blob, mo);
  model::StageCapture cap;
  model::StageHook hook = cap.hook();
  model::RunOptions ro;
  if (a.has("stages")) ro.hook = &hook;
  ro.world_from_pi3 = true;  // the reference's "points" are made with pi3's camera head
  model::ChunkOutput out = net.run(imgs.data(), t, h, w, ro);

  std::vector<Row> rows;
  auto add = [&](const std::string& name, const char* kind, const std::vector<float>& got) {
    Row r;
    r.name = name;
    r.kind = kind;
    std::vector<float> want = ref.read_f32(name);
    if (want.size() != got.size())
      throw file_error(ref_path, "tensor " + name + ": " + std::to_string(want.size()) +
                                     " values, the model gives " + std::to_string(got.size()) +
                                     " (a different configuration or frame size?)");
    r.e = quant::compare(want, got);
    r.ok = r.e.max_rel <= tol && r.e.n_nonfinite == 0;
    rows.push_back(r);
  };
  const std::map<std::string, const std::vector<float>*> outputs = {
      {"local_points", &out.local_points}, {"points", &out.world_points}, {"conf", &out.conf}};
  for (const auto& [name, v] : outputs)
    if (ref.find(name)) add(name, "output", *v);
  if (ref.find("camera_poses") && !out.pi3_poses.empty())
    add("camera_poses", "output", flatten(out.pi3_poses));
  if (ref.find("ffvo_poses") && !out.poses.empty()) add("ffvo_poses", "output", flatten(out.poses));
  if (a.has("stages")) {
    for (const auto& tensor : ref.tensors()) {
      auto c = cap.data.find(tensor.name);
      bool is_output = false;
      for (const auto& r : rows) is_output |= r.name == tensor.name;
      if (c != cap.data.end() && !is_output) add(tensor.name, "stage", c->second);
    }
  }
  if (rows.empty()) throw file_error(ref_path, "no tensor of the dump matches a model output");

  int bad = 0;
  double worst = 0;
  std::string worst_name;
  for (const auto& r : rows) {
    bad += !r.ok;
    if (r.e.max_rel > worst) {
      worst = r.e.max_rel;
      worst_name = r.name;
    }
    if (!a.has("quiet") || !r.ok)
      std::printf("%-6s %-40s max-rel %.3e  cosine %.9f  %s\n", r.kind.c_str(), r.name.c_str(),
                  r.e.max_rel, r.e.cosine, r.ok ? "ok" : "FAIL");
  }
  std::printf("compare: %zu tensors, %d above tol %.1e, worst %.3e (%s), T=%d %dx%d, ISA %s\n",
              rows.size(), bad, tol, worst, worst_name.c_str(), t, w, h, isa_name(active_isa()));
  if (!a.str("json").empty()) {
    Json j = Json::object();
    j["model"] = blob;
    j["reference"] = ref_path;
    j["tol"] = tol;
    j["isa"] = isa_name(active_isa());
    j["frames"] = t;
    j["width"] = w;
    j["height"] = h;
    Json arr = Json::array();
    for (const auto& r : rows) {
      Json e = quant::error_stats_json(r.e);
      e["name"] = r.name;
      e["kind"] = r.kind;
      e["ok"] = r.ok;
      arr.push_back(e);
    }
    j["tensors"] = arr;
    write_file_atomic(a.str("json"), j.dump(1) + "\n");
  }
  return bad ? kExitFailure : kExitOk;
}

}  // namespace

FFVO_COMMAND(compare, "check a blob against a PyTorch reference dump, output by output", cmd_compare);

}  // namespace ffvo::cli
