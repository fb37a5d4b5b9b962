// CPU feature detection and the ISA level the kernels dispatch on.
#pragma once
#include <string>

namespace ffvo {

// Ordered: each level implies the ones below it.
//   Generic  portable C++ (also the first ARM path)
//   Avx2     AVX2 + FMA + F16C
//   Avx512   AVX-512 F/BW/VL/DQ, with the OS saving opmask + ZMM state (XCR0)
//   Vnni     + AVX512-VNNI (vpdpbusd)
//   Bf16     + AVX512-BF16 (vdpbf16ps)
enum class Isa : int { Generic = 0, Avx2 = 1, Avx512 = 2, Vnni = 3, Bf16 = 4 };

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
Isa detected_isa();            // best level this CPU + OS support
Isa active_isa();              // min(detected, FFVO_MAX_ISA cap, set_max_isa cap)
void set_max_isa(Isa cap);     // programmatic cap (tests, benches); also reapplies the env cap
const char* isa_name(Isa isa);  // "generic", "avx2", "avx512", "vnni", "bf16"
// Parses a level name; returns false for an unknown name.
bool parse_isa(const std::string& name, Isa* out);

}  // namespace ffvo
