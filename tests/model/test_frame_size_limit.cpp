// Regression from the image-input hardening (docs/hardening.md): the width-518 rule scales a
// frame's height with its aspect ratio, so a valid but narrow, tall image asked for a network
// input of gigabytes. The size check now refuses it, naming the file, before anything is resized.
#include <gtest/gtest.h>
#include <unistd.h>

#include "ffvo/model/image_io.h"
#include "ffvo/model/preprocess.h"
#include "ffvo/runtime/error.h"

using namespace ffvo::model;

TEST(FrameSizeLimit, NarrowTallFrameIsRefusedNamingTheFile) {
  std::string p = testing::TempDir() + "/narrow_" + std::to_string(getpid()) + ".png";
  RgbImage img;
  img.width = 1;
  img.height = 4000;  // -> 518 x 2072000 at width 518
  img.rgb.assign(size_t(img.height) * 3, 90);
  write_png(p, img);
  try {
    load_frames({p}, SizeRule::Width518, FrameRequirements{});
    FAIL() << "no error";
  } catch (const ffvo::Error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find(p), std::string::npos) << m;
    EXPECT_NE(m.find("larger than"), std::string::npos) << m;
  }
}

TEST(FrameSizeLimit, DrivingFramesStayWellInside) {
  FrameRequirements req;
  for (Size2 o : {Size2{1241, 376}, Size2{1920, 1080}, Size2{640, 480}, Size2{1080, 1920}}) {
    Size2 s = size_fixed_width(o.width, o.height, 518);
    EXPECT_NO_THROW(check_frame_size("frame", s, req)) << o.width << "x" << o.height;
    EXPECT_NO_THROW(check_frame_size("frame", size_pixel_budget(o.width, o.height), req));
  }
  EXPECT_THROW(check_frame_size("frame", Size2{518, 14 * 600}, req), ffvo::Error);
}
