// Tests that read the sibling ../shared folder (published evaluation outputs, KITTI ground truth,
// the spec's tensor list) skip with one line naming what is missing when a clone has no such
// folder, instead of failing (issue 16 §3). CI, where the folder exists, runs them all.
#pragma once
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <string>

namespace ffvo_test {
inline bool shared_exists(const std::string& rel) {
  struct stat st{};
  return ::stat((std::string(FFVO_SHARED_DIR) + "/" + rel).c_str(), &st) == 0;
}
}  // namespace ffvo_test

// Skips the calling test unless ../shared/<rel> exists.
#define FFVO_REQUIRE_SHARED(rel)                                                        \
  do {                                                                                  \
    if (!ffvo_test::shared_exists(rel))                                                 \
      GTEST_SKIP() << "needs " << FFVO_SHARED_DIR << "/" << (rel)                       \
                   << " (the sibling shared/ folder, README \"Test data\"): not found"; \
  } while (0)
