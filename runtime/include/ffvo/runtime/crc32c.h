// CRC-32C (Castagnoli, the iSCSI / ext4 polynomial 0x1EDC6F41, reflected), used for the
// weight-blob checksums. crc32c("123456789") == 0xE3069283.
// x86-64 with SSE4.2 uses the crc32 instruction (crc32c_avx2.cpp, chosen when the active ISA
// is avx2 or higher, every such CPU has SSE4.2); everything else uses a slicing-by-8 table.
#pragma once
#include <cstddef>
#include <cstdint>

namespace ffvo {

// Continues a running CRC: crc32c(b, nb, crc32c(a, na)) == crc32c(a || b).
uint32_t crc32c(const void* data, size_t n, uint32_t crc = 0);

// The portable path, always available (tests compare both paths).
uint32_t crc32c_portable(const void* data, size_t n, uint32_t crc = 0);

// Name of the path crc32c() takes now ("sse4.2" or "table").
const char* crc32c_impl_name();

}  // namespace ffvo
