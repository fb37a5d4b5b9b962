// Frame sources: natural sort, selection, folder layouts (plain, KITTI, TUM), bad input.
#include <gtest/gtest.h>

#include <fstream>

#include "ffvo/model/image_io.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/error.h"
#include "ffvo/pipeline/frame_source.h"

using namespace ffvo;
using namespace ffvo;

namespace {
std::string fresh_dir(const std::string& name) {
  std::string d = std::string(::testing::TempDir()) + "ffvo_fs_" + name;
  std::string cmd = "rm -rf '" + d + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  make_dirs(d);
  return d;
}
void write_frame(const std::string& path, int w, int h, uint8_t v) {
  model::RgbImage img;
  img.width = w;
  img.height = h;
  img.rgb.assign(size_t(w) * h * 3, v);
  model::write_png(path, img);
}
}  // namespace

TEST(NaturalSort, DigitRunsCompareByValue) {
  std::vector<std::string> v = {"f10.png", "f9.png", "f1.png", "f100.png", "g1.png", "f09b.png"};
  std::sort(v.begin(), v.end(), natural_less);
  std::vector<std::string> want = {"f1.png", "f9.png", "f09b.png", "f10.png", "f100.png", "g1.png"};
  EXPECT_EQ(v, want);
  EXPECT_FALSE(natural_less("a", "a"));
  EXPECT_TRUE(natural_less("a", "ab"));
  EXPECT_TRUE(natural_less("000123.png", "000124.png"));
}

TEST(FrameSelection, StrideAndRange) {
  FrameSelection s;
  s.start = 2;
  s.end = 11;
  s.stride = 3;
  EXPECT_EQ(select_frames(20, s, "x"), (std::vector<int64_t>{2, 5, 8}));
  s.start = 30;
  EXPECT_THROW(select_frames(20, s, "x"), Error);
  s.start = 0;
  s.stride = 0;
  EXPECT_THROW(select_frames(20, s, "x"), Error);
}

TEST(FrameSource, PlainFolderInNaturalOrder) {
  std::string d = fresh_dir("plain");
  for (int i : {1, 2, 10, 9}) write_frame(d + "/frame_" + std::to_string(i) + ".png", 4, 3, uint8_t(i));
  std::ofstream(d + "/notes.txt") << "not a frame";
  auto src = open_frame_source(d, {});
  ASSERT_EQ(src->size(), 4);
  EXPECT_EQ(src->frame_name(2), d + "/frame_9.png");
  EXPECT_EQ(src->frame_name(3), d + "/frame_10.png");
  auto img = src->read(3);
  EXPECT_EQ(img.width, 4);
  EXPECT_EQ(img.rgb[0], 10);
}

TEST(FrameSource, KittiLayoutWithTimes) {
  std::string d = fresh_dir("kitti");
  make_dirs(d + "/image_2");
  for (int i = 0; i < 3; ++i) write_frame(d + "/image_2/00000" + std::to_string(i) + ".png", 4, 3, 0);
  std::ofstream(d + "/times.txt") << "0.0\n0.1\n0.2\n";
  auto src = open_frame_source(d, {});
  ASSERT_EQ(src->size(), 3);
  EXPECT_DOUBLE_EQ(src->timestamp(2), 0.2);
  std::ofstream(d + "/times.txt") << "0.0\n0.1\n";
  try {
    open_frame_source(d, {});
    FAIL() << "a short times.txt must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("times.txt"), std::string::npos) << e.what();
  }
}

TEST(FrameSource, TumLayout) {
  std::string d = fresh_dir("tum");
  make_dirs(d + "/rgb");
  write_frame(d + "/rgb/a.png", 4, 3, 0);
  write_frame(d + "/rgb/b.png", 4, 3, 0);
  std::ofstream(d + "/rgb.txt") << "# color images\n1305031102.175304 rgb/a.png\n1305031102.211214 rgb/b.png\n";
  auto src = open_frame_source(d, {});
  ASSERT_EQ(src->size(), 2);
  EXPECT_EQ(src->frame_name(1), d + "/rgb/b.png");
  std::ofstream(d + "/rgb.txt") << "1305031102.175304\n";
  try {
    open_frame_source(d, {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("line 1"), std::string::npos) << e.what();
  }
}

TEST(FrameSource, EmptyFolderMissingPathAndUnknownFile) {
  std::string d = fresh_dir("empty");
  EXPECT_THROW(open_frame_source(d, {}), Error);
  EXPECT_THROW(open_frame_source(d + "/nope", {}), Error);
  std::ofstream(d + "/x.bin") << "abc";
  EXPECT_THROW(open_frame_source(d + "/x.bin", {}), Error);
}

TEST(FrameSource, CorruptFrameIsNamed) {
  std::string d = fresh_dir("corrupt");
  write_frame(d + "/0.png", 4, 3, 0);
  std::ofstream(d + "/1.png") << "\x89PNG\r\n\x1a\n garbage";
  auto src = open_frame_source(d, {});
  try {
    src->read(1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("1.png"), std::string::npos) << e.what();
  }
}
