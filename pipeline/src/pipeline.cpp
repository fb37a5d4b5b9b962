#include "ffvo/pipeline/pipeline.h"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

#include "ffvo/model/model.h"
#include "ffvo/model/preprocess.h"
#include "ffvo/pipeline/backend.h"
#include "ffvo/pipeline/chunk_record.h"
#include "ffvo/postopt/chunk_schedule.h"
#include "ffvo/postopt/chunk_store.h"
#include "ffvo/runtime/error.h"

namespace ffvo {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// A complete window on its way to the network.
struct Job {
  int64_t id = 0, begin = 0, end = 0;
  std::vector<model::RgbImage> frames;  // at the network's input size
  Clock::time_point last_in;            // when its last frame arrived
};

std::string describe_model(const PipelineOptions& o) {
  if (!o.model_description.empty()) return o.model_description;
  return o.model_path + " [pose head " + (o.pose_head == PoseHead::kPi3 ? "pi3" : "ffvo") + ", units " +
         (o.pose_in_point_units ? "points" : "scene") + "]";
}

// Copies a caller's 8-bit view into an RGB image (grey replicated), checking the view first.
model::RgbImage to_rgb(const FrameView& v, const std::string& name) {
  if (!v.data) throw Error(name + ": no pixel data (null pointer)");
  if (v.width <= 0 || v.height <= 0)
    throw Error(name + ": size " + std::to_string(v.width) + "x" + std::to_string(v.height) + " is not positive");
  if (v.channels != 1 && v.channels != 3)
    throw Error(name + ": " + std::to_string(v.channels) + " channels (need 3: RGB, or 1: grey)");
  const size_t row = size_t(v.width) * size_t(v.channels);
  const size_t stride = v.stride ? v.stride : row;
  if (stride < row)
    throw Error(name + ": row stride " + std::to_string(stride) + " bytes is less than a row (" + std::to_string(row) +
                " bytes)");
  model::RgbImage img;
  img.width = v.width;
  img.height = v.height;
  img.rgb.resize(size_t(v.width) * size_t(v.height) * 3);
  for (int y = 0; y < v.height; ++y) {
    const uint8_t* src = v.data + size_t(y) * stride;
    uint8_t* dst = img.rgb.data() + size_t(y) * size_t(v.width) * 3;
    if (v.channels == 3) {
      std::copy(src, src + row, dst);
    } else {
      for (int x = 0; x < v.width; ++x) dst[3 * x] = dst[3 * x + 1] = dst[3 * x + 2] = src[x];
    }
  }
  return img;
}

}  // namespace

struct Pipeline::Impl {
  PipelineOptions opt;
  std::unique_ptr<model::Model> net;
  model::RunSettings rs;
  std::unique_ptr<postopt::ChunkStore> store;
  std::unique_ptr<postopt::PostOptimizer> po;
  std::function<void(const ChunkResult&)> on_chunk;
  std::function<void(const LoopUpdate&)> on_loop;
  bool online = false;

  // Producer side (push / finish): only the producer thread touches these.
  bool finished = false;
  int64_t pushed = 0;
  model::Size2 original, net_size;
  double last_ts = 0;
  std::deque<model::RgbImage> buffer;  // resized frames from buffer_begin on
  int64_t buffer_begin = 0;
  int64_t next_window = 0;

  // Worker queue and state: under `mu`.
  std::mutex mu;
  std::condition_variable cv_work, cv_idle;
  std::deque<Job> jobs;
  bool busy = false, stop = false;
  bool finishing = false;  // finish() began: no mid-drive pass (finish() closes the loops itself)
  std::exception_ptr error;
  std::vector<ChunkResult> polled;
  PipelineStats stats;
  std::thread worker;

  // Store, back end and trajectory: under `data_mu` (the worker writes, snapshots read).
  std::mutex data_mu;
  std::vector<Eigen::Isometry3d> traj;  // per frame reported so far
  std::vector<double> times;            // per frame pushed (producer appends under data_mu)
  int64_t final_frames = 0;             // traj[0, final_frames) is final (odometry)
  int chunks_since_pass = 0;            // worker only
  std::optional<LoopUpdate> latest_loop;
  std::optional<PipelineResult> result;

  int64_t step() const { return rs.chunk.value - rs.overlap.value; }

  void check_worker() {
    std::lock_guard<std::mutex> l(mu);
    if (error) std::rethrow_exception(error);
  }

  void enqueue(Job j) {
    std::unique_lock<std::mutex> l(mu);
    cv_idle.wait(l, [&] { return error || int(jobs.size()) < std::max(1, opt.max_pending_chunks); });
    if (error) std::rethrow_exception(error);
    jobs.push_back(std::move(j));
    cv_work.notify_one();
  }

  Job window(int64_t id, int64_t begin, int64_t end, Clock::time_point t) {
    Job j;
    j.id = id;
    j.begin = begin;
    j.end = end;
    j.last_in = t;
    for (int64_t f = begin; f < end; ++f) j.frames.push_back(buffer[size_t(f - buffer_begin)]);
    return j;
  }

  void run_worker() {
    for (;;) {
      Job j;
      {
        std::unique_lock<std::mutex> l(mu);
        cv_work.wait(l, [&] { return stop || !jobs.empty(); });
        if (jobs.empty()) return;  // stop, nothing left
        j = std::move(jobs.front());
        jobs.pop_front();
        busy = true;
      }
      cv_idle.notify_all();
      try {
        process(j);
        bool idle;
        {
          std::lock_guard<std::mutex> l(mu);
          idle = jobs.empty() && !stop && !finishing;
        }
        if (idle) maybe_loop_pass();
      } catch (...) {
        std::lock_guard<std::mutex> l(mu);
        error = std::current_exception();
        jobs.clear();
      }
      {
        std::lock_guard<std::mutex> l(mu);
        busy = false;
        if (error || stop) jobs.clear();
      }
      cv_idle.notify_all();
    }
  }

  void process(const Job& j) {
    ChunkResult r;
    r.chunk = j.id;
    r.begin = j.begin;
    r.end = j.end;
    std::vector<int64_t> ids;
    for (int64_t f = j.begin; f < j.end; ++f) ids.push_back(f);
    postopt::ChunkData d;
    const postopt::ChunkEntry* committed = nullptr;
    {
      std::lock_guard<std::mutex> l(data_mu);
      committed = store->find(postopt::ChunkKind::kSequential, j.id);
      if (committed) {
        d = store->read(*committed, postopt::kChunkAll);
        if (d.frames != ids)
          throw file_error(store->dir() + "/" + committed->file,
                           "holds frames other than " + std::to_string(j.begin) + ".." + std::to_string(j.end - 1) +
                               " (a different run); use a new folder");
        r.resumed = true;
      }
    }
    if (!committed) {
      d = run_chunk(*net, j.frames, ids, postopt::ChunkKind::kSequential, j.id, opt.pose_head, opt.pose_in_point_units,
                    &r.network_s);
      const auto t_store = Clock::now();
      std::lock_guard<std::mutex> l(data_mu);
      if (online && j.end > store->info().n_frames) store->set_frame_count(j.end);
      store->put(d);
      // The back end sees the chunk as stored (points in f16), so a resumed run and `ffvo
      // postopt` on the folder give bitwise the poses of this one.
      d = store->read(postopt::ChunkKind::kSequential, j.id, postopt::kChunkAll);
      r.store_s = seconds_since(t_store);
    }
    {
      std::lock_guard<std::mutex> l(data_mu);
      const auto t_align = Clock::now();
      po->add_chunk(d);
      r.align_s = seconds_since(t_align);
      const postopt::Sim3& S = po->odometry_chunk_to_world().back();
      if (traj.size() < size_t(j.end)) traj.resize(size_t(j.end));
      for (size_t s = 0; s < ids.size(); ++s) {
        Eigen::Isometry3d p = S.apply_to_pose(d.poses[s]);
        r.frames.push_back(ids[s]);
        r.poses.push_back(p);
        if (ids[s] >= final_frames) traj[size_t(ids[s])] = p;
      }
      r.final_frames = final_frames;
      const postopt::PostoptReport& rep = po->report();
      if (j.id > 0 && !rep.sequential.empty()) {
        r.inlier_fraction = rep.sequential.back().inlier_fraction;
        r.rel_rmse = rep.sequential.back().rel_rmse;
      }
      for (const auto& b : rep.bad_chunks)
        if (b.id == j.id) {
          r.flagged = true;
          r.flag_reason += (r.flag_reason.empty() ? "" : "; ") + b.reason;
        }
    }
    r.latency_s = seconds_since(j.last_in);
    {
      std::lock_guard<std::mutex> l(mu);
      stats.chunks_run += !r.resumed;
      stats.chunks_resumed += r.resumed;
      stats.network_s += r.network_s;
      polled.push_back(r);
    }
    if (on_chunk) on_chunk(r);
  }

  // A mid-drive loop pass when one is due (the worker has nothing waiting).
  void maybe_loop_pass() {
    if (opt.live_loop_every <= 0 || !opt.postopt.loops || ++chunks_since_pass < opt.live_loop_every) return;
    LoopUpdate u;
    {
      std::lock_guard<std::mutex> l(data_mu);
      if (po->odometry_chunk_to_world().size() < 3) return;  // loops need three chunks
      chunks_since_pass = 0;
      const auto t0 = Clock::now();
      postopt::LiveLoops live = po->live_loops();
      u.chunks = int64_t(live.chunks);
      u.candidates = live.loops.size();
      u.accepted = live.accepted;
      u.poses = std::move(live.poses);
      u.poses.timestamps.assign(times.begin(), times.begin() + long(u.poses.size()));
      u.seconds = seconds_since(t0);
      latest_loop = u;
    }
    if (on_loop) on_loop(u);
  }

  // Called by the back end (under data_mu, from add_chunk or finish) with frames now final.
  void on_final(const std::vector<int64_t>& frames, const std::vector<Eigen::Isometry3d>& poses) {
    for (size_t i = 0; i < frames.size(); ++i) {
      if (traj.size() <= size_t(frames[i])) traj.resize(size_t(frames[i]) + 1);
      traj[size_t(frames[i])] = poses[i];
      final_frames = std::max(final_frames, frames[i] + 1);
    }
  }

  void wait_idle() {
    std::unique_lock<std::mutex> l(mu);
    cv_idle.wait(l, [&] { return error || (jobs.empty() && !busy); });
    if (error) std::rethrow_exception(error);
  }

  // drop: forget queued windows (the destructor: stop after the chunk in the network).
  void stop_worker(bool drop) {
    {
      std::lock_guard<std::mutex> l(mu);
      stop = true;
      if (drop) jobs.clear();
    }
    cv_work.notify_all();
    if (worker.joinable()) worker.join();
  }
};

Pipeline::Pipeline(const PipelineOptions& opt) : impl_(new Impl) {
  Impl& m = *impl_;
  m.opt = opt;
  if (opt.model_path.empty()) throw Error("pipeline: no model (PipelineOptions::model_path is empty)");
  if (opt.work_dir.empty()) throw Error("pipeline: no work folder for the chunks (PipelineOptions::work_dir is empty)");
  if (opt.resume && opt.expected_frames <= 0)
    throw Error("pipeline: resume needs the input's frame count (PipelineOptions::expected_frames)");
  if (opt.expected_frames < 0) throw Error("pipeline: expected_frames is negative");
  model::ModelOptions mo;
  mo.threads = opt.threads;
  m.net = std::make_unique<model::Model>(opt.model_path, mo);
  if (opt.pose_head == PoseHead::kPi3 && !m.net->has_pi3_camera())
    throw file_error(opt.model_path, "has no pi3 camera head (pose head pi3)");
  m.rs = model::resolve_run_settings(opt.settings, model::read_run_defaults(m.net->weights().blob()),
                              m.net->requirements().patch);
  m.online = opt.expected_frames == 0;
  postopt::ChunkRunInfo info;
  // Online, the count grows with the chunks (ChunkStore::set_frame_count); one frame to start.
  info.n_frames = m.online ? 1 : opt.expected_frames;
  info.chunk_size = m.rs.chunk.value;
  info.overlap = m.rs.overlap.value;
  info.source = opt.source_description;
  info.model = describe_model(opt);
  m.store = std::make_unique<postopt::ChunkStore>(postopt::ChunkStore::create(opt.work_dir, info, opt.resume));
  auto loader = [&m](int64_t id) { return m.store->read(postopt::ChunkKind::kSequential, id, postopt::kChunkAll); };
  postopt::LoopRunner runner;
  if (opt.postopt.loops)
    runner = network_loop_runner(*m.store, *m.net, opt.pose_head, opt.pose_in_point_units);
  m.po = std::make_unique<postopt::PostOptimizer>(opt.postopt, loader, runner);
  m.po->on_final_frames([&m](const std::vector<int64_t>& f, const std::vector<Eigen::Isometry3d>& p) { m.on_final(f, p); });
  m.worker = std::thread([&m] { m.run_worker(); });
}

Pipeline::~Pipeline() { impl_->stop_worker(true); }

const model::RunSettings& Pipeline::settings() const { return impl_->rs; }
model::Model& Pipeline::model() { return *impl_->net; }
const postopt::ChunkStore& Pipeline::store() const { return *impl_->store; }
int64_t Pipeline::frames_pushed() const { return impl_->pushed; }

void Pipeline::on_chunk(std::function<void(const ChunkResult&)> cb) {
  if (impl_->pushed > 0) throw Error("pipeline: on_chunk must be set before the first push");
  impl_->on_chunk = std::move(cb);
}

void Pipeline::push(const FrameView& frame, double timestamp, const std::string& name) {
  Impl& m = *impl_;
  const std::string what = name.empty() ? "frame " + std::to_string(m.pushed) : name;
  if (m.finished) throw Error(what + ": pushed after finish()");
  m.check_worker();
  if (!std::isfinite(timestamp)) throw Error(what + ": timestamp is not a finite number");
  if (m.pushed > 0 && !(timestamp > m.last_ts))
    throw Error(what + ": timestamp " + std::to_string(timestamp) + " s is not after the previous frame's " +
                std::to_string(m.last_ts) + " s");
  if (m.opt.expected_frames > 0 && m.pushed >= m.opt.expected_frames)
    throw Error(what + ": more frames than the " + std::to_string(m.opt.expected_frames) + " expected");
  model::RgbImage img = to_rgb(frame, what);
  const model::Size2 o{img.width, img.height};
  if (m.pushed == 0) {
    m.original = o;
    m.net_size = model::size_fixed_width(o.width, o.height, m.rs.width.value);
    model::check_frame_size(what, m.net_size, m.net->requirements());
  } else if (!(o == m.original)) {
    throw Error(what + ": frame is " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                " but the sequence's first frame is " + std::to_string(m.original.width) + "x" +
                std::to_string(m.original.height));
  }
  m.buffer.push_back(o == m.net_size ? std::move(img) : model::resize_lanczos(img, m.net_size));
  {
    std::lock_guard<std::mutex> l(m.data_mu);
    m.times.push_back(timestamp);
  }
  m.last_ts = timestamp;
  ++m.pushed;
  {
    std::lock_guard<std::mutex> l(m.mu);
    m.stats.frames_pushed = m.pushed;
    m.stats.network_width = m.net_size.width;
    m.stats.network_height = m.net_size.height;
  }
  // A full window goes to the network now; shorter tails wait for finish().
  const auto now = Clock::now();
  while (m.next_window * m.step() + m.rs.chunk.value <= m.pushed) {
    const int64_t b = m.next_window * m.step();
    m.enqueue(m.window(m.next_window, b, b + m.rs.chunk.value, now));
    ++m.next_window;
  }
  // Frames before the next window's first are needed by no chunk still to come.
  while (m.buffer_begin < m.next_window * m.step() && !m.buffer.empty()) {
    m.buffer.pop_front();
    ++m.buffer_begin;
  }
}

void Pipeline::on_loop_update(std::function<void(const LoopUpdate&)> cb) {
  if (impl_->pushed > 0) throw Error("pipeline: on_loop_update must be set before the first push");
  impl_->on_loop = std::move(cb);
}

std::optional<LoopUpdate> Pipeline::latest_loop_update() {
  std::lock_guard<std::mutex> l(impl_->data_mu);
  return impl_->latest_loop;
}

void Pipeline::drain() { impl_->wait_idle(); }

std::vector<ChunkResult> Pipeline::poll() {
  std::lock_guard<std::mutex> l(impl_->mu);
  std::vector<ChunkResult> out;
  out.swap(impl_->polled);
  return out;
}

postopt::Trajectory Pipeline::snapshot_trajectory() {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> l(m.data_mu);
  postopt::Trajectory t;
  if (m.result) return m.result->poses;
  for (int64_t f = 0; f < m.final_frames; ++f) {
    t.poses.push_back(m.traj[size_t(f)]);
    t.timestamps.push_back(m.times[size_t(f)]);
  }
  return t;
}

FusedMap Pipeline::snapshot_map() {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> l(m.data_mu);
  const std::vector<postopt::Sim3> S = m.result ? m.result->chunk_to_world : m.po->odometry_chunk_to_world();
  map::FilterOptions filter;
  filter.conf_threshold = float(m.rs.conf.value);
  filter.edge_filter = m.opt.edge_filter;
  if (S.empty()) return FusedMap{};
  return fuse_chunks(*m.store, S, m.opt.voxel, filter);
}

const PipelineResult& Pipeline::finish() {
  Impl& m = *impl_;
  if (m.finished) {
    if (m.result) return *m.result;
    throw Error("pipeline: finish() failed before; nothing to return");
  }
  m.finished = true;
  if (m.pushed == 0) throw Error("pipeline: finish() with no frames pushed");
  if (m.opt.expected_frames > 0 && m.pushed != m.opt.expected_frames)
    throw Error("pipeline: " + std::to_string(m.pushed) + " frames pushed but " +
                std::to_string(m.opt.expected_frames) + " expected");
  {
    std::lock_guard<std::mutex> l(m.mu);
    m.finishing = true;
  }
  const auto t_in = Clock::now();
  const auto ranges = postopt::chunk_ranges(m.pushed, m.rs.chunk.value, m.rs.overlap.value);
  for (int64_t k = m.next_window; k < int64_t(ranges.size()); ++k)
    m.enqueue(m.window(k, ranges[size_t(k)].begin, ranges[size_t(k)].end, t_in));
  m.next_window = int64_t(ranges.size());
  m.wait_idle();
  m.stop_worker(false);
  m.buffer.clear();
  std::lock_guard<std::mutex> l(m.data_mu);
  if (m.online) m.store->set_frame_count(m.pushed);
  PipelineResult r;
  r.details = m.po->finish();
  r.report = r.details.to_json();
  r.poses = m.po->frame_poses();
  r.odometry = m.po->odometry_poses();
  r.chunk_to_world = m.po->chunk_to_world();
  if (int64_t(r.poses.size()) != m.pushed)
    throw Error("pipeline: the chunks cover " + std::to_string(r.poses.size()) + " of " + std::to_string(m.pushed) +
                " frames");
  r.poses.timestamps = m.times;
  r.odometry.timestamps = m.times;
  m.result = std::move(r);
  return *m.result;
}

FusedMap Pipeline::fuse_map() {
  if (!impl_->result) throw Error("pipeline: fuse_map() before finish()");
  return snapshot_map();
}

PipelineStats Pipeline::stats() {
  std::lock_guard<std::mutex> l(impl_->mu);
  return impl_->stats;
}

}  // namespace ffvo
