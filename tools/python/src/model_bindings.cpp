// ffvo.Model: the network on one chunk of frames, with the pipeline's own pre-processing (the
// fixed-width size rule at the model's width, PIL-exact Lanczos, value / 255), so a frame gives
// the network the same input through the bindings as through `ffvo run`.
#include <pybind11/stl.h>

#include <mutex>
#include <optional>

#include "arrays.h"
#include "bindings.h"
#include "ffvo/model/model.h"
#include "ffvo/model/pose_gauge.h"
#include "ffvo/model/preprocess.h"
#include "ffvo/model/run_settings.h"
#include "ffvo/runtime/error.h"

namespace ffvo::python {
namespace {

class PyModel {
 public:
  PyModel(const py::object& path_arg, int threads) {
    if (threads < 0) throw py::value_error("threads: " + std::to_string(threads) + " is negative (0: every core)");
    const std::string path = fspath(path_arg);
    py::gil_scoped_release nogil;
    model::ModelOptions mo;
    mo.threads = threads;
    net_ = std::make_unique<model::Model>(path, mo);
    defaults_ = model::read_run_defaults(net_->weights().blob());
  }

  // The input width run() uses: the argument, else the blob's native width, else the built-in.
  int resolve_width(std::optional<int> width) const {
    model::RunSettingsRequest req;
    req.width = width;
    req.given_prefix = "argument ";
    return model::resolve_run_settings(req, defaults_, net_->requirements().patch).width.value;
  }

  py::dict run(const py::object& frames, std::optional<int> width, const std::string& pose_units) {
    if (pose_units != "points" && pose_units != "scene")
      throw py::value_error("pose_units: '" + pose_units + "' is not 'points' or 'scene'");
    const ImageArray a = check_frames(frames, "frames");
    const int w = resolve_width(width);
    model::ChunkOutput out;
    model::Size2 size;
    {
      // The array stays alive (the caller holds it) while the GIL is released; it is only read.
      py::gil_scoped_release nogil;
      std::lock_guard<std::mutex> lock(mu_);  // one run at a time: the model's scratch is shared
      size = model::size_fixed_width(a.width, a.height, w);
      model::check_frame_size("frames", size, net_->requirements());
      std::vector<float> chw;
      chw.reserve(size_t(a.frames) * 3 * size_t(size.width) * size_t(size.height));
      for (int64_t f = 0; f < a.frames; ++f) {
        model::RgbImage img = copy_frame(a, f);
        if (!(model::Size2{img.width, img.height} == size)) img = model::resize_lanczos(img, size);
        model::to_chw_float(img, &chw);
      }
      out = net_->run(chw.data(), int(a.frames), size.height, size.width);
      if (!out.poses.empty() && pose_units == "points")
        out.poses = model::poses_in_point_units(out.poses, model::ffvo_point_scale(out.poses, out));
    }
    const py::ssize_t T = out.frames, H = out.height, W = out.width;
    py::dict d;
    if (!out.poses.empty()) d["poses"] = poses_array(out.poses);
    if (!out.pi3_poses.empty()) d["pi3_poses"] = poses_array(out.pi3_poses);
    d["local_points"] = take(std::move(out.local_points), {T, H, W, 3});
    d["confidence"] = take(std::move(out.conf), {T, H, W});
    if (!out.camera_tokens.empty()) d["camera_tokens"] = take(std::move(out.camera_tokens), {T, out.camera_token_dim});
    if (!out.pooled_features.empty()) d["pooled_features"] = take(std::move(out.pooled_features), {T, out.pooled_dim});
    return d;
  }

  model::Model& net() { return *net_; }
  const model::RunDefaults& defaults() const { return defaults_; }

 private:
  std::unique_ptr<model::Model> net_;
  model::RunDefaults defaults_;
  std::mutex mu_;
};

py::object optional_value(const std::optional<int>& v) { return v ? py::object(py::int_(*v)) : py::none(); }

}  // namespace

void bind_model(py::module_& m) {
  py::class_<PyModel>(m, "Model",
                      "The FFVO network (pi3 backbone + FFVO pose decoder) loaded from a .ffvo blob.\n\n"
                      "Model(path, threads=0): threads 0 uses every core. Raises ffvo.Error for a missing,\n"
                      "truncated or foreign blob.")
      .def(py::init<const py::object&, int>(), py::arg("path"), py::arg("threads") = 0)
      .def("run", &PyModel::run, py::arg("frames"), py::kw_only(), py::arg("width") = py::none(),
           py::arg("pose_units") = "points",
           "Runs the network on one chunk: frames (T, H, W, 3) uint8 RGB (rows and frames may have any\n"
           "stride; pixels must be contiguous). Frames are resized as `ffvo run` resizes them: to `width`\n"
           "(default: the model's native width) with the height on the patch grid, PIL-exact Lanczos.\n"
           "Returns a dict of numpy arrays at the network's size (h, w):\n"
           "  poses (T, 4, 4) float64, camera-to-world in frame 0's gauge (FFVO decoder; pose_units\n"
           "    'points': translations in the point maps' unit, as the pipeline uses them; 'scene': as\n"
           "    the decoder gives them), absent for a blob without the decoder\n"
           "  pi3_poses (T, 4, 4) float64, pi3's camera head, when the blob has it\n"
           "  local_points (T, h, w, 3) float32, camera frame (OpenCV axes), z = depth\n"
           "  confidence (T, h, w) float32, logits (sigmoid gives the map's confidence)\n"
           "  camera_tokens / pooled_features (T, D) float32, the loop-detection descriptors\n"
           "The GIL is released while the network runs.")
      .def_property_readonly("width", [](const PyModel& s) { return s.resolve_width(std::nullopt); },
                             "the input width run() uses by default (the blob's native width, else 518)")
      .def_property_readonly("run_defaults",
                             [](const PyModel& s) {
                               const model::RunDefaults& d = s.defaults();
                               py::dict r;
                               r["width"] = optional_value(d.input_width);
                               r["chunk"] = optional_value(d.chunk);
                               r["overlap"] = optional_value(d.overlap);
                               r["conf"] = d.conf ? py::object(py::float_(*d.conf)) : py::none();
                               return r;
                             },
                             "the settings the blob carries (`ffvo defaults`); None where it names none")
      .def_property_readonly("has_pose_decoder", [](PyModel& s) { return s.net().has_pose_decoder(); })
      .def_property_readonly("has_pi3_camera", [](PyModel& s) { return s.net().has_pi3_camera(); })
      .def_property_readonly("patch", [](PyModel& s) { return s.net().requirements().patch; });
}

}  // namespace ffvo::python
