// A private scratch folder for targets whose code under test writes files or needs a folder
// layout (trajectory writers, KITTI/TUM frame folders). It lives in /dev/shm (memory, no disk
// wear at tens of thousands of executions per second) and is removed when the fuzzer exits.
#pragma once
#include <cstdlib>
#include <string>

#include <ftw.h>
#include <unistd.h>

class FuzzScratchDir {
 public:
  FuzzScratchDir() {
    std::string base = ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    std::string tmpl = base + "/ffvo_fuzz_XXXXXX";
    if (::mkdtemp(&tmpl[0])) path_ = tmpl;
  }
  ~FuzzScratchDir() {
    if (!path_.empty())
      ::nftw(path_.c_str(), [](const char* p, const struct stat*, int, struct FTW*) { return ::remove(p); },
             16, FTW_DEPTH | FTW_PHYS);
  }
  FuzzScratchDir(const FuzzScratchDir&) = delete;
  FuzzScratchDir& operator=(const FuzzScratchDir&) = delete;
  bool ok() const { return !path_.empty(); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};
