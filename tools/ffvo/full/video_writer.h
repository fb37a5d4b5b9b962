// A video file written through OpenCV's VideoWriter from RGB frames (the viewer library stays
// free of OpenCV). The codec is the best that opens: H.264 ('avc1') for .mp4 / .mov / .mkv,
// else MPEG-4 part 2 ('mp4v'); Motion JPEG for .avi. Frames go to a temporary name next to
// the output, renamed over it by finish(); an unfinished writer removes its temporary file.
#pragma once
#include <memory>
#include <string>

#include "ffvo/viewer/image.h"

namespace ffvo::cli {

class VideoFileWriter {
 public:
  // Throws ffvo::Error naming the file when its folder is missing or not writable, or when no
  // codec opens.
  VideoFileWriter(const std::string& path, int width, int height, double fps);
  ~VideoFileWriter();
  VideoFileWriter(const VideoFileWriter&) = delete;
  VideoFileWriter& operator=(const VideoFileWriter&) = delete;

  void write(const viewer::Image& frame);  // frame must be width x height
  void finish();                           // closes and renames; throws when that fails
  const std::string& codec() const { return codec_; }  // e.g. "H.264 (avc1)"
  long frames() const { return frames_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_, tmp_, codec_;
  int width_, height_;
  long frames_ = 0;
  bool done_ = false;
};

}  // namespace ffvo::cli
