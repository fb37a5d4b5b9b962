// Video files through OpenCV's FFmpeg backend. Frames are decoded in order; chunks overlap,
// so the most recent frames are kept in a small cache and an earlier frame outside it is
// reached by reopening and decoding forward (seeking in compressed video is not frame exact).
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <sys/stat.h>

#include <cmath>
#include <cstring>
#include <deque>

#include "ffvo/runtime/error.h"
#include "ffvo/pipeline/frame_source.h"

namespace ffvo {
namespace {

class VideoSource : public FrameSource {
 public:
  VideoSource(const std::string& path, const FrameSelection& sel) : path_(path) {
    open();
    // The container's count is a claim: a damaged header said 10^18 frames and the selection
    // below asked for that many indices (out of memory; found by fuzz/fuzz_video), and a double
    // beyond int64 does not convert. A frame takes at least a byte of the file, so a count
    // beyond the file's size (or none at all) is replaced by counting frames once.
    const double claimed = cap_.get(cv::CAP_PROP_FRAME_COUNT);
    struct stat st;
    const double bytes = ::stat(path_.c_str(), &st) == 0 ? double(st.st_size) : 0.0;
    int64_t n = claimed >= 1 && claimed <= bytes ? int64_t(claimed) : 0;
    fps_ = cap_.get(cv::CAP_PROP_FPS);
    if (!(fps_ > 0) || !std::isfinite(fps_)) fps_ = 10.0;
    if (n <= 0) {
      cv::Mat m;
      n = 0;
      try {
        while (decode_next(m)) ++n;
      } catch (const Error& e) {
        throw file_error(path_, std::string("cannot count its frames: ") + e.what());
      }
      open();
    }
    if (n <= 0) throw file_error(path_, "video has no decodable frames");
    index_ = select_frames(n, sel, path_);
    for (int64_t i : index_) times_.push_back(double(i) / fps_);
    description_ = "video " + path_ + " (" + std::to_string(n) + " frames at " + std::to_string(fps_) +
                   " fps, " + std::to_string(index_.size()) + " selected)";
  }

  std::string frame_name(int64_t i) const override {
    return path_ + " frame " + std::to_string(index_[size_t(i)]);
  }

  model::RgbImage read(int64_t i) override {
    int64_t want = index_[size_t(i)];
    for (const auto& c : cache_)
      if (c.first == want) return c.second;
    if (want < next_) open();
    cv::Mat bgr;
    while (next_ <= want) {
      bool ok = false;
      try {
        ok = decode_next(bgr);
      } catch (const Error& e) {
        throw Error(frame_name(i) + ": cannot decode this frame: " + e.what());
      }
      if (!ok) throw Error(frame_name(i) + ": cannot decode this frame");
      ++next_;
    }
    model::RgbImage img;
    img.width = bgr.cols;
    img.height = bgr.rows;
    cv::Mat rgb;
    try {
      if (bgr.channels() == 1) cv::cvtColor(bgr, rgb, cv::COLOR_GRAY2RGB);
      else if (bgr.channels() == 4) cv::cvtColor(bgr, rgb, cv::COLOR_BGRA2RGB);
      else cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    } catch (const cv::Exception& e) {
      throw Error(frame_name(i) + ": cannot convert this frame to RGB: OpenCV: " + e.err);
    }
    if (rgb.depth() != CV_8U) throw Error(frame_name(i) + ": not an 8-bit video");
    img.rgb.resize(size_t(img.width) * img.height * 3);
    for (int y = 0; y < img.height; ++y)
      std::memcpy(&img.rgb[size_t(y) * img.width * 3], rgb.ptr(y), size_t(img.width) * 3);
    cache_.emplace_back(want, img);
    if (cache_.size() > kCache) cache_.pop_front();
    return img;
  }

 private:
  static constexpr size_t kCache = 256;  // covers the default 120/60 chunk overlap
  // One decoded frame. OpenCV reports some damaged streams by throwing cv::Exception (e.g. an
  // assertion on the frame's row step), which used to escape as an "internal error" without the
  // file's name (found by fuzz/fuzz_video): here it becomes an ffvo::Error.
  bool decode_next(cv::Mat& m) {
    try {
      return cap_.read(m) && !m.empty();
    } catch (const cv::Exception& e) {
      throw Error("OpenCV: " + e.err);
    }
  }
  void open() {
    cap_.release();
    bool opened = false;
    try {
      opened = cap_.open(path_, cv::CAP_FFMPEG) || cap_.open(path_);
    } catch (const cv::Exception& e) {
      throw file_error(path_, "cannot open video: OpenCV: " + e.err);
    }
    if (!opened) throw file_error(path_, "cannot open video (unreadable, or a codec OpenCV's FFmpeg lacks)");
    next_ = 0;
  }
  std::string path_;
  cv::VideoCapture cap_;
  double fps_ = 10.0;
  int64_t next_ = 0;
  std::deque<std::pair<int64_t, model::RgbImage>> cache_;
};

}  // namespace

std::unique_ptr<FrameSource> open_video_source(const std::string& path, const FrameSelection& sel) {
  return std::make_unique<VideoSource>(path, sel);
}

}  // namespace ffvo
