// CRC-32C, portable slicing-by-8 path and the dispatch to the SSE4.2 instruction path.
#include "ffvo/runtime/crc32c.h"

#include <cstring>

#include "ffvo/runtime/cpu.h"

namespace ffvo {

#if defined(__x86_64__) || defined(_M_X64)
uint32_t crc32c_sse42(const void* data, size_t n, uint32_t crc);  // crc32c_avx2.cpp
#define FFVO_HAVE_CRC32C_SSE42 1
#endif

namespace {

constexpr uint32_t kPoly = 0x82F63B78u;  // 0x1EDC6F41 bit-reversed

struct Tables {
  uint32_t t[8][256];
  Tables() {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ kPoly : c >> 1;
      t[0][i] = c;
    }
    for (uint32_t i = 0; i < 256; ++i)
      for (int s = 1; s < 8; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xff];
  }
};

const Tables& tables() {
  static const Tables t;
  return t;
}

bool use_sse42() {
#if FFVO_HAVE_CRC32C_SSE42
  // Every AVX2 CPU has SSE4.2; the avx2 TU is the one compiled with an ISA that includes it.
  return active_isa() >= Isa::Avx2;
#else
  return false;
#endif
}

}  // namespace

uint32_t crc32c_portable(const void* data, size_t n, uint32_t crc) {
  const Tables& T = tables();
  const uint8_t* p = static_cast<const uint8_t*>(data);
  uint32_t c = ~crc;
  while (n >= 8) {
    uint32_t lo, hi;
    std::memcpy(&lo, p, 4);
    std::memcpy(&hi, p + 4, 4);
    lo ^= c;  // little-endian hosts only (x86-64, aarch64)
    c = T.t[7][lo & 0xff] ^ T.t[6][(lo >> 8) & 0xff] ^ T.t[5][(lo >> 16) & 0xff] ^
        T.t[4][lo >> 24] ^ T.t[3][hi & 0xff] ^ T.t[2][(hi >> 8) & 0xff] ^
        T.t[1][(hi >> 16) & 0xff] ^ T.t[0][hi >> 24];
    p += 8;
    n -= 8;
  }
  while (n--) c = (c >> 8) ^ T.t[0][(c ^ *p++) & 0xff];
  return ~c;
}

uint32_t crc32c(const void* data, size_t n, uint32_t crc) {
#if FFVO_HAVE_CRC32C_SSE42
  if (use_sse42()) return crc32c_sse42(data, n, crc);
#endif
  return crc32c_portable(data, n, crc);
}

const char* crc32c_impl_name() { return use_sse42() ? "sse4.2" : "table"; }

}  // namespace ffvo
