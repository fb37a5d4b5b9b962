// main() of the suites that ctest runs once per ISA level (test_runtime, test_model): a level
// above what this CPU has is reported as skipped (exit 77, the entries' SKIP_RETURN_CODE)
// instead of silently re-running the best level the CPU does have (issue 16 §3), and the log
// names the CPU and the level actually run.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "ffvo/runtime/cpu.h"

int main(int argc, char** argv) {
  using namespace ffvo;
  const char* cap = std::getenv("FFVO_MAX_ISA");
  Isa want = detected_isa();
  if (cap && *cap && !parse_isa(cap, &want)) {
    std::fprintf(stderr, "FFVO_MAX_ISA=%s: unknown ISA level\n", cap);
    return 2;
  }
  const char* brand = cpu_features().brand.c_str();
  if (!(detected_isa() >= want)) {
    std::printf("SKIPPED: FFVO_MAX_ISA=%s is above this CPU (%s, best level %s)\n", cap, brand,
                isa_name(detected_isa()));
    return 77;
  }
  std::printf("ISA level %s on %s (best level %s)\n", isa_name(active_isa()), brand,
              isa_name(detected_isa()));
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
