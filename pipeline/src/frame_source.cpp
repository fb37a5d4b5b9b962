#include "ffvo/pipeline/frame_source.h"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "ffvo/runtime/error.h"

namespace ffvo {

bool natural_less(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(uint8_t(a[i])) && std::isdigit(uint8_t(b[j]))) {
      size_t i0 = i, j0 = j;
      while (i0 < a.size() && a[i0] == '0') ++i0;  // leading zeros do not change the value
      while (j0 < b.size() && b[j0] == '0') ++j0;
      size_t i1 = i0, j1 = j0;
      while (i1 < a.size() && std::isdigit(uint8_t(a[i1]))) ++i1;
      while (j1 < b.size() && std::isdigit(uint8_t(b[j1]))) ++j1;
      if (i1 - i0 != j1 - j0) return i1 - i0 < j1 - j0;
      int c = a.compare(i0, i1 - i0, b, j0, j1 - j0);
      if (c != 0) return c < 0;
      if (i1 - i != j1 - j) return i1 - i < j1 - j;  // "01" before "1"? shorter run first
      i = i1;
      j = j1;
      continue;
    }
    if (a[i] != b[j]) return uint8_t(a[i]) < uint8_t(b[j]);
    ++i;
    ++j;
  }
  return a.size() - i < b.size() - j;
}

std::vector<int64_t> select_frames(int64_t n, const FrameSelection& sel, const std::string& what) {
  if (sel.stride < 1) throw Error("--stride must be >= 1");
  if (sel.start < 0) throw Error("--start must be >= 0");
  int64_t end = sel.end < 0 ? n : std::min(sel.end, n);
  std::vector<int64_t> idx;
  for (int64_t i = sel.start; i < end; i += sel.stride) idx.push_back(i);
  if (idx.empty())
    throw file_error(what, "no frames selected (" + std::to_string(n) + " frames, start " +
                               std::to_string(sel.start) + ", end " + std::to_string(sel.end) + ")");
  return idx;
}

namespace {

bool is_dir(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}
bool is_file(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
std::string lower(std::string s) {
  for (auto& c : s) c = char(std::tolower(uint8_t(c)));
  return s;
}
bool has_image_ext(const std::string& name) {
  std::string l = lower(name);
  for (const char* e : {".png", ".jpg", ".jpeg"}) {
    size_t n = std::strlen(e);
    if (l.size() > n && l.compare(l.size() - n, n, e) == 0) return true;
  }
  return false;
}

std::vector<std::string> list_images(const std::string& dir) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) throw file_error(dir, "cannot open folder");
  std::vector<std::string> names;
  while (dirent* e = ::readdir(d)) {
    std::string n = e->d_name;
    if (n[0] != '.' && has_image_ext(n) && is_file(dir + "/" + n)) names.push_back(n);
  }
  ::closedir(d);
  std::sort(names.begin(), names.end(), natural_less);
  return names;
}

class ImageListSource : public FrameSource {
 public:
  ImageListSource(std::string root, std::vector<std::string> files, std::vector<double> times,
                  const FrameSelection& sel, std::string kind)
      : root_(std::move(root)), files_(std::move(files)) {
    if (files_.empty()) throw file_error(root_, "no PNG or JPEG frames found");
    index_ = select_frames(int64_t(files_.size()), sel, root_);
    for (int64_t i : index_) times_.push_back(times.empty() ? double(i) : times[size_t(i)]);
    description_ = kind + " " + root_ + " (" + std::to_string(files_.size()) + " frames, " +
                   std::to_string(index_.size()) + " selected)";
  }
  std::string frame_name(int64_t i) const override { return root_ + "/" + files_[size_t(index_[size_t(i)])]; }
  model::RgbImage read(int64_t i) override { return model::read_image(frame_name(i)); }

 private:
  std::string root_;
  std::vector<std::string> files_;
};

// KITTI times.txt: one timestamp (s) per line, as many lines as images.
std::vector<double> read_times(const std::string& path, size_t expected) {
  std::vector<double> t;
  std::ifstream in(path);
  if (!in) return t;
  std::string line;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    char* end = nullptr;
    double v = std::strtod(line.c_str(), &end);
    if (end == line.c_str() || !std::isfinite(v))
      throw file_error(path, "line " + std::to_string(ln) + ": not a timestamp: '" + line + "'");
    t.push_back(v);
  }
  if (t.size() != expected)
    throw file_error(path, std::to_string(t.size()) + " timestamps for " + std::to_string(expected) + " images");
  return t;
}

// TUM rgb.txt: "# comment" lines, then "timestamp filename" per frame.
std::unique_ptr<FrameSource> open_tum(const std::string& dir, const FrameSelection& sel) {
  std::string list = dir + "/rgb.txt";
  std::ifstream in(list);
  if (!in) throw file_error(list, "cannot open");
  std::vector<std::string> files;
  std::vector<double> times;
  std::string line;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    size_t b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos || line[b] == '#') continue;
    std::istringstream ss(line);
    double t;
    std::string f;
    if (!(ss >> t >> f) || !std::isfinite(t))
      throw file_error(list, "line " + std::to_string(ln) + ": expected 'timestamp filename', got '" + line + "'");
    if (!times.empty() && t < times.back())
      throw file_error(list, "line " + std::to_string(ln) + ": timestamps go backwards");
    files.push_back(f);
    times.push_back(t);
  }
  return std::make_unique<ImageListSource>(dir, files, times, sel, "TUM folder");
}

}  // namespace

bool is_video_path(const std::string& path) {
  std::string l = lower(path);
  for (const char* e : {".mp4", ".avi", ".mkv", ".mov", ".webm"}) {
    size_t n = std::strlen(e);
    if (l.size() > n && l.compare(l.size() - n, n, e) == 0) return true;
  }
  return false;
}

std::unique_ptr<FrameSource> open_frame_source(const std::string& path, const FrameSelection& sel) {
  if (is_dir(path)) {
    // KITTI: the left colour camera (image_2/) when the sequence has it, else the left grey
    // camera (image_0/, the odometry benchmark's own frames; grey comes in as RGB).
    for (const char* cam : {"/image_2", "/image_0"}) {
      if (!is_dir(path + cam)) continue;
      std::string img = path + cam;
      auto files = list_images(img);
      auto times = read_times(path + "/times.txt", files.size());
      return std::make_unique<ImageListSource>(img, files, times, sel, "KITTI sequence");
    }
    if (is_file(path + "/rgb.txt")) return open_tum(path, sel);
    return std::make_unique<ImageListSource>(path, list_images(path), std::vector<double>{}, sel,
                                             "image folder");
  }
  if (!is_file(path)) throw file_error(path, "no such file or folder");
  if (is_video_path(path)) return open_video_source(path, sel);
  throw file_error(path, "not a folder of frames or a video file (mp4, avi, mkv, mov, webm)");
}

}  // namespace ffvo
