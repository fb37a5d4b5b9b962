// remove_stale_temporaries: a run killed mid-write leaves "<name>.tmp.<pid>"; the next run on the
// folder removes those of dead writers (and its own) and keeps a live writer's.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "ffvo/runtime/atomic_file.h"

namespace {

bool exists(const std::string& p) { return ::access(p.c_str(), F_OK) == 0; }
void touch(const std::string& p) { std::ofstream(p) << "x"; }

pid_t dead_pid() {
  pid_t c = ::fork();
  if (c == 0) ::_exit(0);
  int st = 0;
  ::waitpid(c, &st, 0);
  return c;
}

}  // namespace

TEST(StaleTemporaries, RemovesDeadWritersKeepsLiveOnesAndOtherFiles) {
  std::string dir = ::testing::TempDir() + "ffvo_stale_" + std::to_string(::getpid());
  ffvo::make_dirs(dir);
  const std::string dead = dir + "/chunk_000001.bin.tmp." + std::to_string(dead_pid());
  const std::string mine = dir + "/poses_kitti.txt.tmp." + std::to_string(::getpid());
  const std::string live = dir + "/manifest.json.tmp." + std::to_string(::getppid());
  const std::string not_pid = dir + "/notes.tmp.abc", plain = dir + "/chunk_000000.bin";
  for (const auto& p : {dead, mine, live, not_pid, plain}) touch(p);
  EXPECT_EQ(ffvo::remove_stale_temporaries(dir), 2);
  EXPECT_FALSE(exists(dead));
  EXPECT_FALSE(exists(mine));
  EXPECT_TRUE(exists(live));
  EXPECT_TRUE(exists(not_pid));
  EXPECT_TRUE(exists(plain));
  EXPECT_EQ(ffvo::remove_stale_temporaries(dir + "/missing"), 0);
  std::system(("rm -rf '" + dir + "'").c_str());
}
