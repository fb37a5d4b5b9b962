// CPU feature detection and the ISA level the kernels dispatch on.
#pragma once
#include <string>

namespace ffvo {

// Two chains of levels that share Generic at the bottom; within a chain each level implies the
// ones below it.
//   Generic   portable C++ (every architecture)
//   x86-64:   Avx2      AVX2 + FMA + F16C
//             Avx512    AVX-512 F/BW/VL/DQ, with the OS saving opmask + ZMM state (XCR0)
//             Vnni      + AVX512-VNNI (vpdpbusd)
//             Bf16      + AVX512-BF16 (vdpbf16ps)
//   aarch64:  Neon      Advanced SIMD (every aarch64 CPU)
//             NeonDot   + dot product (SDOT, FEAT_DotProd, HWCAP_ASIMDDP)
//             NeonFp16  + dotprod + fp16 arithmetic (FEAT_FP16, HWCAP_ASIMDHP)
enum class Isa : int {
  Generic = 0, Avx2 = 1, Avx512 = 2, Vnni = 3, Bf16 = 4, Neon = 5, NeonDot = 6, NeonFp16 = 7
};
constexpr int kIsaCount = 8;

// Comparisons only order levels of one chain: a level of the other architecture is neither
// above nor below (so `isa >= Isa::Avx2` is false on an aarch64 CPU, and `isa >= Isa::Neon`
// false on x86). Generic is below every other level. These replace the built-in enum
// comparisons for Isa; x86 levels compare exactly as before.
constexpr bool isa_is_arm(Isa a) { return int(a) >= int(Isa::Neon); }
constexpr bool isa_comparable(Isa a, Isa b) {
  return a == Isa::Generic || b == Isa::Generic || isa_is_arm(a) == isa_is_arm(b);
}
constexpr bool operator<(Isa a, Isa b) { return isa_comparable(a, b) && int(a) < int(b); }
constexpr bool operator>(Isa a, Isa b) { return b < a; }
constexpr bool operator<=(Isa a, Isa b) { return isa_comparable(a, b) && int(a) <= int(b); }
constexpr bool operator>=(Isa a, Isa b) { return b <= a; }

struct CpuFeatures {
  bool avx2 = false, fma = false, f16c = false;
  bool avx512f = false, avx512bw = false, avx512vl = false, avx512dq = false;
  bool avx512vnni = false, avx512bf16 = false, avx512fp16 = false;
  bool amx_tile = false, amx_int8 = false, amx_bf16 = false;
  bool os_avx = false, os_avx512 = false;  // XCR0: YMM / opmask+ZMM state saved by the OS
  bool neon = false, neon_dotprod = false, neon_fp16 = false;
  std::string brand;
};

const CpuFeatures& cpu_features();
// Whether this process may use AMX tile data: the CPU has AMX-TILE, the OS saves ZMM state, and
// Linux granted the tile state (ARCH_REQ_XCOMP_PERM, asked once). Callers still check
// amx_int8 / amx_bf16 for the instructions they use. Always false off x86-64.
bool amx_tiles_permitted();
// The AMX switch shared by the AMX kernels (int8 GEMM, bf16 attention): on unless the
// environment variable FFVO_AMX=0 or set_amx_allowed(false) says otherwise. Whether AMX runs
// also needs amx_tiles_permitted() and the Bf16 ISA level.
bool amx_allowed();
void set_amx_allowed(bool on);
Isa detected_isa();            // best level this CPU + OS support
Isa active_isa();              // min(detected, FFVO_MAX_ISA cap, set_max_isa cap)
// Programmatic cap (tests, benches); also reapplies the env cap. A cap of the other
// architecture's chain (e.g. Isa::Bf16 on aarch64) caps nothing: it reads as "the top".
void set_max_isa(Isa cap);
// "generic", "avx2", "avx512", "vnni", "bf16", "neon", "neon_dot", "neon_fp16"
const char* isa_name(Isa isa);
// Parses a level name; returns false for an unknown name.
bool parse_isa(const std::string& name, Isa* out);

}  // namespace ffvo
