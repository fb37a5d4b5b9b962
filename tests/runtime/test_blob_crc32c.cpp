// CRC-32C: the published check value, streaming, and the SSE4.2 path against the table path
// at every length and misalignment that the 3-stream block code has edges for.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/crc32c.h"

using namespace ffvo;

TEST(Crc32c, CheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc32c(s, 9), 0xE3069283u);
  EXPECT_EQ(crc32c_portable(s, 9), 0xE3069283u);
  EXPECT_EQ(crc32c(s, 0), 0u);
  // RFC 3720 B.4: 32 bytes of zeros / of 0xff.
  std::vector<uint8_t> z(32, 0), f(32, 0xff);
  EXPECT_EQ(crc32c(z.data(), 32), 0x8A9136AAu);
  EXPECT_EQ(crc32c(f.data(), 32), 0x62A8AB43u);
  std::printf("crc32c path at isa %s: %s\n", isa_name(active_isa()), crc32c_impl_name());
}

TEST(Crc32c, PathFollowsIsaCap) {
  if (active_isa() == Isa::Generic) {
    EXPECT_STREQ(crc32c_impl_name(), "table");
  }
#if defined(__x86_64__)
  if (active_isa() >= Isa::Avx2) {
    EXPECT_STREQ(crc32c_impl_name(), "sse4.2");
  }
#endif
}

TEST(Crc32c, StreamingEqualsWhole) {
  std::mt19937 rng(7);
  std::vector<uint8_t> buf(100000);
  for (auto& b : buf) b = uint8_t(rng());
  uint32_t whole = crc32c(buf.data(), buf.size());
  for (size_t cut : {size_t(0), size_t(1), size_t(7), size_t(8191), size_t(24576), size_t(99999)}) {
    uint32_t c = crc32c(buf.data(), cut);
    c = crc32c(buf.data() + cut, buf.size() - cut, c);
    EXPECT_EQ(c, whole) << "cut at " << cut;
  }
}

TEST(Crc32c, ActivePathMatchesPortable) {
  std::mt19937 rng(11);
  std::vector<uint8_t> buf(3 * 8192 * 3 + 64);
  for (auto& b : buf) b = uint8_t(rng());
  std::vector<size_t> lengths = {0, 1, 7, 8, 9, 63, 64, 65, 8191, 8192, 24575, 24576, 24577,
                                 3 * 24576 - 1, 3 * 24576, 3 * 24576 + 13};
  for (size_t len : lengths)
    for (size_t off : {0, 1, 3, 5}) {
      if (off + len > buf.size()) continue;
      EXPECT_EQ(crc32c(buf.data() + off, len, 0x12345678u),
                crc32c_portable(buf.data() + off, len, 0x12345678u))
          << "len " << len << " offset " << off;
    }
}
