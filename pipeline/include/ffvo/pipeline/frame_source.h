// Where the frames of a run come from: an image folder (natural sort, so frame_10 follows
// frame_9), a KITTI sequence folder (image_2/ or image_0/ + times.txt), a TUM folder (rgb.txt), or a video
// file (mp4, avi, mkv, mov; through OpenCV, full build only). Stride and range select frames.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ffvo/model/image_io.h"

namespace ffvo {

struct FrameSelection {
  int64_t start = 0;  // first source frame (before the stride)
  int64_t end = -1;   // one past the last source frame; -1: to the end
  int stride = 1;     // keep every stride-th frame from start
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  int64_t size() const { return int64_t(index_.size()); }
  // What the user should read in a message about frame i ("image_2/000123.png", "drive.mp4
  // frame 1230").
  virtual std::string frame_name(int64_t i) const = 0;
  virtual model::RgbImage read(int64_t i) = 0;  // throws ffvo::Error naming the frame
  double timestamp(int64_t i) const { return times_[size_t(i)]; }
  int64_t source_index(int64_t i) const { return index_[size_t(i)]; }
  const std::string& description() const { return description_; }

 protected:
  std::vector<int64_t> index_;  // selected frames -> source frame number
  std::vector<double> times_;   // seconds, per selected frame
  std::string description_;
};

// Chooses the source kind from what `path` is. Throws ffvo::Error naming the path for an empty
// folder, an unknown file type, or a selection with no frames.
std::unique_ptr<FrameSource> open_frame_source(const std::string& path, const FrameSelection& sel);

// "a2" < "a10": digit runs compare by value, everything else bytewise.
bool natural_less(const std::string& a, const std::string& b);

// Applies the selection to n source frames; throws when nothing is left.
std::vector<int64_t> select_frames(int64_t n, const FrameSelection& sel, const std::string& what);

// Video files, implemented in full/video_source.cpp (OpenCV); the runtime-only build refuses.
std::unique_ptr<FrameSource> open_video_source(const std::string& path, const FrameSelection& sel);
bool is_video_path(const std::string& path);

}  // namespace ffvo
