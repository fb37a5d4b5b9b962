// libFuzzer target: video input of `ffvo run` through the frame source (pipeline/src/
// frame_source.cpp's dispatch by extension, then pipeline/src/video_source_opencv.cpp:
// OpenCV's FFmpeg backend, the frame count, frame selection, decoding in order, colour
// conversion). The input is written once per execution to a .mkv file in memory (/dev/shm;
// FFmpeg probes the content, not the name); at most kMaxFrames frames are decoded, so a long
// stream costs no more than a short one. Any input must give a source of at least one frame
// whose frames decode to RGB images matching their size (or fail as an ffvo::Error), or an
// ffvo::Error. (Frames of differing sizes are refused later, by ffvo::Pipeline::push.)
// OpenCV and FFmpeg are the system's libraries, not instrumented (coverage is our code's only);
// the GStreamer fallback of video_source_opencv.cpp's open() is not exercised (see Initialize).
#include <cstdlib>
#include <string>

#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"
#include "ffvo/pipeline/frame_source.h"
#include "fuzz_scratch_dir.h"

namespace {
constexpr int64_t kMaxFrames = 4;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // FFmpeg's own log lines for broken streams (OpenCV reads this when it first loads FFmpeg).
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 1);
  setenv("OPENCV_LOG_LEVEL", "SILENT", 1);
  // Only the FFmpeg backend: the source's fallback open (any backend) would otherwise try
  // GStreamer, the image-sequence reader and gphoto2's camera scan (libusb) on every rejected
  // input, 1-2 s each, and those leak. Priority 0 disables a backend (Debian's OpenCV 4.6 has these).
  for (const char* b : {"GSTREAMER", "INTEL_MFX", "V4L2", "CV_IMAGES", "CV_MJPEG", "FIREWIRE", "UEYE",
                        "GPHOTO2"})
    setenv((std::string("OPENCV_VIDEOIO_PRIORITY_") + b).c_str(), "0", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static FuzzScratchDir scratch;
  if (!scratch.ok()) return 0;
  const std::string path = scratch.path() + "/in.mkv";
  ffvo::write_file_atomic(path, data, size);
  try {
    auto src = ffvo::open_frame_source(path, ffvo::FrameSelection{});
    if (src->size() <= 0) std::abort();
    for (int64_t i = 0; i < src->size() && i < kMaxFrames; ++i) {
      if (src->source_index(i) != i) std::abort();
      ffvo::model::RgbImage img;
      try {
        img = src->read(i);
      } catch (const ffvo::Error&) {
        break;  // a frame the container lists but the stream cannot decode
      }
      if (img.width <= 0 || img.height <= 0 || img.rgb.size() != size_t(img.width) * size_t(img.height) * 3)
        std::abort();
    }
  } catch (const ffvo::Error&) {
  }
  return 0;
}
