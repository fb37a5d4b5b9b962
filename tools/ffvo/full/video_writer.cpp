#include "video_writer.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "ffvo/runtime/error.h"

namespace ffvo::cli {

struct VideoFileWriter::Impl {
  cv::VideoWriter writer;
};

namespace {

std::string lower_extension(const std::string& path) {
  const size_t dot = path.find_last_of('.'), slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot);
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

}  // namespace

VideoFileWriter::VideoFileWriter(const std::string& path, int width, int height, double fps)
    : impl_(new Impl), path_(path), width_(width), height_(height) {
  const std::string ext = lower_extension(path);
  if (ext != ".mp4" && ext != ".mov" && ext != ".mkv" && ext != ".avi")
    throw file_error(path, "a video must end in .mp4, .mov, .mkv or .avi");
  if (width < 2 || height < 2 || width % 2 || height % 2)
    throw Error("video: the frame size must be even and at least 2x2 (got " + std::to_string(width) + "x" +
                std::to_string(height) + ")");
  if (!(fps > 0 && fps <= 240)) throw Error("video: --fps must be in (0, 240]");
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  if (access(dir.c_str(), W_OK) != 0)
    throw file_error(path, std::string("cannot write here: folder '") + dir + "': " + std::strerror(errno));
  // OpenCV picks the container from the extension, so the temporary name keeps it.
  tmp_ = path.substr(0, path.size() - ext.size()) + ".partial-" + std::to_string(getpid()) + ext;
  struct Candidate { const char* fourcc; const char* name; };
  static const Candidate kMp4[] = {{"avc1", "H.264 (avc1)"}, {"mp4v", "MPEG-4 part 2 (mp4v)"}};
  static const Candidate kAvi[] = {{"MJPG", "Motion JPEG (MJPG)"}};
  const bool avi = ext == ".avi";
  const Candidate* first = avi ? kAvi : kMp4;
  const Candidate* last = avi ? kAvi + 1 : kMp4 + 2;
  for (const Candidate* c = first; c != last; ++c) {
    const std::string f = c->fourcc;
    if (impl_->writer.open(tmp_, cv::CAP_FFMPEG, cv::VideoWriter::fourcc(f[0], f[1], f[2], f[3]), fps,
                           cv::Size(width, height), true)) {
      codec_ = c->name;
      return;
    }
  }
  std::remove(tmp_.c_str());
  throw file_error(path, "OpenCV's video writer (FFmpeg) opens no codec for this container");
}

VideoFileWriter::~VideoFileWriter() {
  if (done_) return;
  impl_->writer.release();
  std::remove(tmp_.c_str());  // nothing half-written is left behind
}

void VideoFileWriter::write(const viewer::Image& frame) {
  if (frame.width != width_ || frame.height != height_) throw Error("video: a frame of the wrong size");
  cv::Mat rgb(height_, width_, CV_8UC3, const_cast<uint8_t*>(frame.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  impl_->writer.write(bgr);
  ++frames_;
}

void VideoFileWriter::finish() {
  impl_->writer.release();
  FILE* f = std::fopen(tmp_.c_str(), "rb");
  long size = 0;
  if (f) {
    std::fseek(f, 0, SEEK_END);
    size = std::ftell(f);
    std::fclose(f);
  }
  if (size <= 0) {
    std::remove(tmp_.c_str());
    throw file_error(path_, "the video writer produced no data (disk full?)");
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp_.c_str());
    throw file_error(path_, "cannot rename the finished video into place: " + why);
  }
  done_ = true;
}

}  // namespace ffvo::cli
