// ffvo.Pipeline: ffvo::Pipeline for Python. What the wrapper adds is the threading contract:
//   - push / finish / fuse_map / snapshot_map release the GIL (the network, the disk and the back
//     end run without it) and are serialised, since the C++ object allows one producer thread;
//   - the chunk callback runs on the pipeline's worker thread and takes the GIL for the call;
//     from inside it, the calls that wait for that worker (push, finish, close, ...) are refused
//     instead of deadlocking, and a Python exception in it stops the pipeline: the next push or
//     finish raises ffvo.Error with its message (committed chunks stay: resume=True continues);
//   - close() (also the context manager's exit, the destructor and interpreter exit) stops the
//     worker after the chunk it is running, with the GIL released so a callback in flight ends.
#include <pybind11/stl.h>

#include <atomic>
#include <mutex>
#include <optional>
#include <set>
#include <shared_mutex>

#include "arrays.h"
#include "bindings.h"
#include "ffvo/runtime/error.h"
#include "pipeline_results.h"

namespace ffvo::python {
namespace {

thread_local bool t_in_callback = false;  // this thread is running a pipeline's chunk callback

class PyPipeline;
std::set<PyPipeline*>& live() {  // under the GIL; closed at interpreter exit
  static std::set<PyPipeline*> s;
  return s;
}

class PyPipeline {
 public:
  explicit PyPipeline(const PipelineOptions& o) {
    {
      py::gil_scoped_release nogil;
      p_ = std::make_unique<Pipeline>(o);
    }
    p_->on_chunk([this](const ChunkResult& r) { deliver(r); });
    raw_.store(p_.get());
    live().insert(this);
  }

  ~PyPipeline() {
    try {
      close();
    } catch (const std::exception&) {
      // close() throws only from inside a callback, where the caller holds a reference (deliver).
    }
    live().erase(this);
  }

  void close() {
    if (t_in_callback) throw Error("pipeline: close() cannot be called from the on_chunk callback (it runs on the pipeline's worker thread)");
    closing_.store(true);
    py::gil_scoped_release nogil;  // a callback waiting for the GIL can then return
    std::unique_lock<std::shared_mutex> life(life_);
    raw_.store(nullptr);
    p_.reset();  // stops after the chunk in the network; that chunk is committed
  }

  void set_callback(const py::object& cb) {
    if (!cb.is_none() && !PyCallable_Check(cb.ptr())) throw py::type_error("on_chunk: expected a callable or None");
    callback_ = cb;
    has_callback_.store(!cb.is_none());
  }

  // f(pipeline) with the GIL released and the pipeline kept alive; `producer` calls are also
  // serialised. Inside a callback (GIL held, on the worker) only non-producer calls run.
  template <typename F>
  auto call(const char* what, bool producer, F&& f) {
    if (t_in_callback) {
      if (producer)
        throw Error(std::string("pipeline: ") + what +
                    "() cannot be called from the on_chunk callback (it runs on the pipeline's worker thread)");
      Pipeline* p = raw_.load();  // alive: deleting it joins this very thread first
      if (!p) throw Error(std::string("pipeline: ") + what + "() after close()");
      return f(*p);
    }
    py::gil_scoped_release nogil;
    std::shared_lock<std::shared_mutex> life(life_);
    Pipeline* p = raw_.load();
    if (!p) throw Error(std::string("pipeline: ") + what + "() after close()");
    std::unique_lock<std::mutex> serial(producer_, std::defer_lock);
    if (producer) serial.lock();
    return f(*p);
  }

 private:
  // On the worker thread, after the chunk is committed and queued for poll().
  void deliver(const ChunkResult& r) {
    if (closing_.load() || !has_callback_.load()) return;
    py::gil_scoped_acquire gil;
    if (closing_.load() || callback_.is_none()) return;
    // References for the call: the callback may replace itself or drop the last reference to
    // the pipeline, and neither may be freed while it runs.
    py::object self = py::cast(this, py::return_value_policy::reference);
    py::object cb = callback_;
    t_in_callback = true;
    struct Reset {
      ~Reset() { t_in_callback = false; }
    } reset;
    try {
      cb(chunk_dict(r));
    } catch (py::error_already_set& e) {
      throw Error("on_chunk callback raised " + std::string(e.what()) + " (chunk " + std::to_string(r.chunk) +
                  " is committed; the pipeline stopped)");
    }
  }

  std::unique_ptr<Pipeline> p_;
  std::atomic<Pipeline*> raw_{nullptr};
  std::shared_mutex life_;  // shared: a call uses the pipeline; unique: close() deletes it
  std::mutex producer_;
  std::atomic<bool> closing_{false}, has_callback_{false};
  py::object callback_ = py::none();  // touched only under the GIL
};

PoseHead parse_pose_head(const std::string& s) {
  if (s == "ffvo") return PoseHead::kFfvo;
  if (s == "pi3") return PoseHead::kPi3;
  throw py::value_error("pose_head: '" + s + "' is not 'ffvo' or 'pi3'");
}

std::unique_ptr<PyPipeline> make_pipeline(const py::object& model_path, const py::object& work_dir,
                                          std::optional<int> width, std::optional<int> chunk,
                                          std::optional<int> overlap, std::optional<double> conf, int threads,
                                          bool loops, int64_t expected_frames, bool resume,
                                          const std::string& pose_head, const std::string& pose_units, double voxel,
                                          bool edge_filter, int max_pending_chunks, int live_loop_every) {
  if (threads < 0) throw py::value_error("threads: " + std::to_string(threads) + " is negative (0: every core)");
  if (pose_units != "points" && pose_units != "scene")
    throw py::value_error("pose_units: '" + pose_units + "' is not 'points' or 'scene'");
  if (!(voxel >= 0)) throw py::value_error("voxel: must be >= 0 (0: from the first chunk's depth)");
  if (max_pending_chunks < 1) throw py::value_error("max_pending_chunks: must be at least 1");
  if (live_loop_every < 0) throw py::value_error("live_loop_every: must be >= 0 (0: loops only in finish())");
  PipelineOptions o;
  o.model_path = fspath(model_path);
  o.work_dir = fspath(work_dir);
  o.threads = threads;
  o.settings.width = width;
  o.settings.chunk = chunk;
  o.settings.overlap = overlap;
  o.settings.conf = conf;
  o.settings.given_prefix = "argument ";
  o.pose_head = parse_pose_head(pose_head);
  o.pose_in_point_units = pose_units == "points";
  o.expected_frames = expected_frames;
  o.resume = resume;
  o.source_description = "frames pushed through ffvo.Pipeline (Python)";
  o.postopt.loops = loops;  // the rest: the CLI's flag defaults (PipelineOptions)
  o.voxel = voxel;
  o.edge_filter = edge_filter;
  o.max_pending_chunks = max_pending_chunks;
  o.live_loop_every = live_loop_every;
  return std::make_unique<PyPipeline>(o);
}

void push(PyPipeline& s, const py::object& frame, double timestamp, const std::optional<std::string>& name) {
  const ImageArray a = check_frame(frame, name ? *name : "frame");
  FrameView v;
  v.data = a.data;
  v.width = a.width;
  v.height = a.height;
  v.channels = a.channels;
  v.stride = a.row_stride;
  // The array stays alive (the caller holds it); push() copies what it keeps before returning.
  s.call("push", true, [&](Pipeline& p) {
    p.push(v, timestamp, name ? *name : std::string());
    return 0;
  });
}

}  // namespace

void bind_pipeline(py::module_& m) {
  // Pipelines still open at interpreter exit are closed while threads can still take the GIL.
  py::module_::import("atexit").attr("register")(py::cpp_function([] {
    const std::set<PyPipeline*> open = live();
    for (PyPipeline* p : open) p->close();
  }));

  py::class_<PyPipeline>(m, "Pipeline",
                         "The online pipeline (ffvo::Pipeline): push frames, get poses as chunks complete,\n"
                         "finish() to close loops and get the final trajectory. docs/python.md has the API.")
      .def(py::init(&make_pipeline), py::arg("model_path"), py::arg("work_dir"), py::kw_only(),
           py::arg("width") = py::none(), py::arg("chunk") = py::none(), py::arg("overlap") = py::none(),
           py::arg("conf") = py::none(), py::arg("threads") = 0, py::arg("loops") = true,
           py::arg("expected_frames") = 0, py::arg("resume") = false, py::arg("pose_head") = "ffvo",
           py::arg("pose_units") = "points", py::arg("voxel") = 0.0, py::arg("edge_filter") = true,
           py::arg("max_pending_chunks") = 1, py::arg("live_loop_every") = 0,
           "Loads the model and opens (or, with resume=True, resumes) the chunk store in work_dir.\n"
           "width / chunk / overlap / conf: None takes the model's own (its blob's run defaults).")
      .def("push", &push, py::arg("frame"), py::arg("timestamp"), py::arg("name") = py::none(),
           "One frame: (H, W, 3) RGB or (H, W) grey uint8, rows at any stride, pixels contiguous;\n"
           "timestamps in seconds, strictly increasing. Blocks (GIL released) only while\n"
           "max_pending_chunks windows wait for the network. Raises ffvo.Error for a frame of another\n"
           "size, a timestamp not after the last, a push after finish(), or a failure of the worker.")
      .def("poll",
           [](PyPipeline& s) {
             std::vector<ChunkResult> rs = s.call("poll", false, [](Pipeline& p) { return p.poll(); });
             py::list out;
             for (const ChunkResult& r : rs) out.append(chunk_dict(r));
             return out;
           },
           "The chunks completed since the last poll, in order, as dicts (chunk, begin, end, frames,\n"
           "poses (N, 4, 4), final_frames, inlier_fraction, rel_rmse, flagged, flag_reason, network_s, store_s, align_s,\n"
           "latency_s, resumed).")
      .def("drain",
           [](PyPipeline& s) {
             s.call("drain", true, [](Pipeline& p) {
               p.drain();
               return 0;
             });
           },
           "Waits until every complete window pushed so far is processed (and a mid-drive loop pass\n"
           "it made due has run); raises a worker failure.")
      .def("latest_loop_update",
           [](PyPipeline& s) -> py::object {
             std::optional<LoopUpdate> u =
                 s.call("latest_loop_update", false, [](Pipeline& p) { return p.latest_loop_update(); });
             if (!u) return py::none();
             py::dict d;
             d["chunks"] = u->chunks;
             d["candidates"] = u->candidates;
             d["accepted"] = u->accepted;
             d["poses"] = poses_array(u->poses.poses);
             d["seconds"] = u->seconds;
             return std::move(d);
           },
           "The latest mid-drive loop pass (live_loop_every > 0) as a dict (chunks, candidates,\n"
           "accepted, poses (N, 4, 4) with the loops closed, seconds), or None before the first.")
      .def("on_chunk", &PyPipeline::set_callback, py::arg("callback"),
           "callback(chunk_dict) for each completed chunk, or None. It runs on the pipeline's worker\n"
           "thread holding the GIL: keep it short. poll() still returns every chunk.")
      .def("snapshot_trajectory",
           [](PyPipeline& s) {
             postopt::Trajectory t = s.call("snapshot_trajectory", false, [](Pipeline& p) { return p.snapshot_trajectory(); });
             return poses_array(t.poses);
           },
           "(N, 4, 4) camera-to-world poses of the frames that are final so far (odometry; after\n"
           "finish(): the final trajectory).")
      .def("snapshot_map",
           [](PyPipeline& s) { return map_dict(s.call("snapshot_map", true, [](Pipeline& p) { return p.snapshot_map(); })); },
           "The map fused from the chunks committed so far (reads them from disk), as fuse_map().")
      .def("finish",
           [](PyPipeline& s) {
             PipelineResult r = s.call("finish", true, [](Pipeline& p) { return p.finish(); });
             return result_dict(r);
           },
           "Runs the tail chunk, closes loops, solves the pose graph; returns a dict: poses (N, 4, 4),\n"
           "odometry (N, 4, 4), timestamps (N,), chunk_to_world [(s, R (3, 3), t (3,)), ...] and\n"
           "report (postopt.json as a dict). Once; later calls return the same.")
      .def("fuse_map",
           [](PyPipeline& s) { return map_dict(s.call("fuse_map", true, [](Pipeline& p) { return p.fuse_map(); })); },
           "The global cloud after finish(): points (N, 3) float32, colors (N, 3) uint8, confidence (N,)\n"
           "float32 (sigmoid), frame (N,) int32, voxel, voxels, frames, memory_mib.")
      .def("close", &PyPipeline::close,
           "Stops the worker after the chunk it is running (committed) and frees the model. Idempotent.")
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](PyPipeline& s, const py::args&) { s.close(); })
      .def_property_readonly(
          "settings",
          [](PyPipeline& s) {
            return settings_dict(s.call("settings", false, [](Pipeline& p) { return p.settings(); }));
          },
          "{'width': {'value': 224, 'origin': 'from the model'}, 'chunk': ..., 'overlap': ..., 'conf': ...}")
      .def_property_readonly(
          "settings_text",
          [](PyPipeline& s) { return s.call("settings_text", false, [](Pipeline& p) { return p.settings().describe(); }); },
          "what the CLI prints: 'width 224 (from the model), chunk 24 (from the model), ...'")
      .def_property_readonly(
          "stats", [](PyPipeline& s) { return stats_dict(s.call("stats", false, [](Pipeline& p) { return p.stats(); })); },
          "frames_pushed, chunks_run, chunks_resumed, network_s, network_width, network_height")
      .def_property_readonly(
          "work_dir", [](PyPipeline& s) { return s.call("work_dir", false, [](Pipeline& p) { return p.store().dir(); }); });
}

}  // namespace ffvo::python
