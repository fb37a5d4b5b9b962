// The scratch arena: alignment, mark/reset reuse, and no new blocks after a warm-up pass.
#include <gtest/gtest.h>

#include <cstdint>

#include "ffvo/runtime/arena.h"
#include "ffvo/runtime/error.h"

using namespace ffvo;

TEST(Arena, AllocationsAreAlignedAndDisjoint) {
  Arena a;
  uint8_t* prev = nullptr;
  for (size_t n : {1, 3, 64, 65, 1000, 7}) {
    uint8_t* p = static_cast<uint8_t*>(a.alloc(n));
    ASSERT_EQ(reinterpret_cast<uintptr_t>(p) % Arena::kAlign, 0u);
    if (prev) {
      EXPECT_GE(p, prev + 1);
    }
    for (size_t i = 0; i < n; ++i) p[i] = uint8_t(i);  // writable (ASan checks the bounds)
    prev = p;
  }
}

TEST(Arena, ResetToMarkReusesTheSameMemory) {
  Arena a;
  a.alloc(100);
  const Arena::Mark m = a.mark();
  void* p1 = a.alloc(5000);
  a.reset(m);
  void* p2 = a.alloc(5000);
  EXPECT_EQ(p1, p2);
  EXPECT_THROW(a.reset(Arena::Mark{5, 0}), Error);  // a mark past the current position
}

TEST(Arena, SecondPassAllocatesNothingAfterConsolidate) {
  Arena a;
  auto pass = [&] {
    for (int i = 0; i < 6; ++i) a.alloc(size_t(700) << 10);  // spills past the 1 MiB block
  };
  pass();
  EXPECT_GT(a.block_count(), 1u);
  a.reset();
  a.consolidate();
  EXPECT_EQ(a.block_count(), 1u);
  const size_t cap = a.capacity();
  for (int r = 0; r < 3; ++r) {
    pass();
    a.reset();
    EXPECT_EQ(a.block_count(), 1u);
    EXPECT_EQ(a.capacity(), cap);
  }
  EXPECT_GE(a.high_water(), size_t(6) * (700 << 10));
}
