// Internal: the AMX tile configuration shared by the AMX kernels (int8 GEMM, bf16 attention).
// Every kernel uses all eight tiles as 16 rows x 64 bytes (16 int32 / f32 columns, 64 u8 / s8,
// or 32 bf16), so one configuration serves all; a kernel loads it at the start of a task and
// releases the tile state at the end (the state is per thread). Inline assembly: no compiler
// flag needed, but callers must have checked amx_tiles_permitted() and the instruction set.
#pragma once
#include <cstdint>

namespace ffvo {
namespace amx {
namespace {  // internal linkage: included by per-ISA files only (isa_local.h)

struct alignas(64) TileConfig {
  uint8_t palette = 1, start_row = 0;
  uint8_t reserved[14] = {};
  uint16_t colsb[16] = {};
  uint8_t rows[16] = {};
};

inline void configure_tiles() {
  TileConfig cfg;
  for (int t = 0; t < 8; ++t) {
    cfg.colsb[t] = 64;
    cfg.rows[t] = 16;
  }
  __asm__ volatile("ldtilecfg %0" : : "m"(cfg));
}

inline void release_tiles() { __asm__ volatile("tilerelease" ::); }

}  // namespace
}  // namespace amx
}  // namespace ffvo
