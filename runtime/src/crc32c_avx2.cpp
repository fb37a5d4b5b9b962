// CRC-32C with the SSE4.2 crc32 instruction. Lives in an *_avx2.cpp file because that is the
// per-ISA TU class whose flags (-mavx2, implying -msse4.2) allow it; baseline x86-64 lacks
// SSE4.2. Three independent streams hide the instruction's 3-cycle latency; they are merged
// with a carry-less "shift by L bytes" done by table-free polynomial multiplication in
// software (once per 3*L-byte block, so its cost is negligible).
#include <nmmintrin.h>

#include <stdint.h>
#include <string.h>

namespace ffvo {
namespace {

constexpr uint32_t kPoly = 0x82F63B78u;

// Multiplies two elements of GF(2)[x]/P in the reflected bit order used by CRC-32C.
uint32_t gf_mul(uint32_t a, uint32_t b) {
  uint32_t r = 0;
  for (int i = 0; i < 32; ++i) {
    if (a & 0x80000000u) r ^= b;
    a <<= 1;
    b = (b & 1) ? (b >> 1) ^ kPoly : b >> 1;
  }
  return r;
}

// x^(8*n) mod P (reflected): the factor that moves a CRC state across n zero bytes.
uint32_t x_pow_bytes(uint64_t n) {
  uint32_t result = 0x80000000u;  // 1
  uint32_t sq = 0x00800000u;      // x^8
  while (n) {
    if (n & 1) result = gf_mul(result, sq);
    sq = gf_mul(sq, sq);
    n >>= 1;
  }
  return result;
}

uint64_t load64(const uint8_t* p) {
  uint64_t v;
  memcpy(&v, p, 8);
  return v;
}

constexpr size_t kStripe = 8192;  // bytes per stream per block

}  // namespace

uint32_t crc32c_sse42(const void* data, size_t n, uint32_t crc) {
  static const uint32_t shift = x_pow_bytes(kStripe);
  const uint8_t* p = static_cast<const uint8_t*>(data);
  uint64_t c0 = ~crc;
  while (n >= 3 * kStripe) {
    uint64_t c1 = 0, c2 = 0;
    for (size_t i = 0; i < kStripe; i += 8) {
      c0 = _mm_crc32_u64(c0, load64(p + i));
      c1 = _mm_crc32_u64(c1, load64(p + kStripe + i));
      c2 = _mm_crc32_u64(c2, load64(p + 2 * kStripe + i));
    }
    // crc(A||B) state = shift(crc_state(A), |B|) ^ state(B) with state(B) started at 0.
    c0 = gf_mul(uint32_t(c0), shift) ^ uint32_t(c1);
    c0 = gf_mul(uint32_t(c0), shift) ^ uint32_t(c2);
    p += 3 * kStripe;
    n -= 3 * kStripe;
  }
  while (n >= 8) {
    c0 = _mm_crc32_u64(c0, load64(p));
    p += 8;
    n -= 8;
  }
  uint32_t c = uint32_t(c0);
  while (n--) c = _mm_crc32_u8(c, *p++);
  return ~c;
}

}  // namespace ffvo
