// Video input without OpenCV (the frame-source fuzz target is built so): refused with the reason.

#include "ffvo/runtime/error.h"
#include "ffvo/pipeline/frame_source.h"

namespace ffvo {
std::unique_ptr<FrameSource> open_video_source(const std::string& path, const FrameSelection&) {
  throw file_error(path, "video input needs the full build (OpenCV); extract frames to a folder");
}
}  // namespace ffvo

