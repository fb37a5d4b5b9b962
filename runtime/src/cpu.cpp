// cpuid + xgetbv detection. The OS-support check matters: a CPU may report AVX-512 while the OS
// does not save ZMM/opmask state (XCR0 bits 5-7); using it then faults. ggml's scorer still
// carries "FIXME: this does not check for OS support" - we do check.
#include "ffvo/runtime/cpu.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

#if defined(__x86_64__) || defined(_M_X64)
#include <cpuid.h>
#include <sys/syscall.h>
#include <unistd.h>
#define FFVO_X86 1
#endif
#if defined(__aarch64__)
#include <sys/auxv.h>
#include <asm/hwcap.h>
#endif

namespace ffvo {
namespace {

#if FFVO_X86
uint64_t xgetbv0() {
  uint32_t lo, hi;
  __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  return (uint64_t(hi) << 32) | lo;
}
#endif

CpuFeatures detect() {
  CpuFeatures f;
#if FFVO_X86
  unsigned a, b, c, d;
  unsigned max_leaf = __get_cpuid_max(0, nullptr);
  if (max_leaf >= 1) {
    __cpuid_count(1, 0, a, b, c, d);
    bool osxsave = (c >> 27) & 1;
    f.fma = (c >> 12) & 1;
    f.f16c = (c >> 29) & 1;
    bool avx = (c >> 28) & 1;
    if (osxsave && avx) {
      uint64_t xcr0 = xgetbv0();
      f.os_avx = (xcr0 & 0x6) == 0x6;             // SSE + YMM state
      f.os_avx512 = f.os_avx && (xcr0 & 0xe0) == 0xe0;  // opmask + ZMM_Hi256 + Hi16_ZMM
    }
  }
  if (max_leaf >= 7) {
    __cpuid_count(7, 0, a, b, c, d);
    f.avx2 = ((b >> 5) & 1) && f.os_avx;
    f.avx512f = ((b >> 16) & 1) && f.os_avx512;
    f.avx512dq = ((b >> 17) & 1) && f.os_avx512;
    f.avx512bw = ((b >> 30) & 1) && f.os_avx512;
    f.avx512vl = ((b >> 31) & 1) && f.os_avx512;
    f.avx512vnni = ((c >> 11) & 1) && f.os_avx512;
    f.avx512fp16 = ((d >> 23) & 1) && f.os_avx512;
    f.amx_bf16 = (d >> 22) & 1;
    f.amx_tile = (d >> 24) & 1;
    f.amx_int8 = (d >> 25) & 1;
    __cpuid_count(7, 1, a, b, c, d);
    f.avx512bf16 = ((a >> 5) & 1) && f.os_avx512;
  }
  f.fma = f.fma && f.os_avx;
  f.f16c = f.f16c && f.os_avx;
  unsigned ext = __get_cpuid_max(0x80000000u, nullptr);
  if (ext >= 0x80000004u) {
    char brand[49] = {0};
    for (unsigned i = 0; i < 3; ++i) {
      __cpuid(0x80000002u + i, a, b, c, d);
      std::memcpy(brand + 16 * i + 0, &a, 4);
      std::memcpy(brand + 16 * i + 4, &b, 4);
      std::memcpy(brand + 16 * i + 8, &c, 4);
      std::memcpy(brand + 16 * i + 12, &d, 4);
    }
    f.brand = brand;
  }
#elif defined(__aarch64__)
  f.neon = true;
  unsigned long hw = getauxval(AT_HWCAP);
#ifdef HWCAP_ASIMDDP
  f.neon_dotprod = hw & HWCAP_ASIMDDP;
#endif
#ifdef HWCAP_ASIMDHP
  f.neon_fp16 = hw & HWCAP_ASIMDHP;
#endif
  f.brand = "aarch64";
#endif
  return f;
}

Isa level_of(const CpuFeatures& f) {
#if defined(__aarch64__)
  // fp16 without dotprod does not occur in shipped cores (both are Armv8.2 options that every
  // fp16 core also has); NeonFp16 still requires both, so the level stays a chain.
  if (!f.neon) return Isa::Generic;
  if (!f.neon_dotprod) return Isa::Neon;
  if (!f.neon_fp16) return Isa::NeonDot;
  return Isa::NeonFp16;
#else
  if (!(f.avx2 && f.fma && f.f16c)) return Isa::Generic;
  if (!(f.avx512f && f.avx512bw && f.avx512vl && f.avx512dq)) return Isa::Avx2;
  if (!f.avx512vnni) return Isa::Avx512;
  if (!f.avx512bf16) return Isa::Vnni;
  return Isa::Bf16;
#endif
}

std::atomic<int> g_cap{-1};  // -1: not yet computed
std::mutex g_mu;

constexpr int kNoCap = kIsaCount;  // above every level of either chain

// A cap from the other architecture's chain caps nothing here (see cpu.h).
int own_chain_cap(Isa cap) {
  return isa_comparable(cap, detected_isa()) ? int(cap) : kNoCap;
}

int env_cap() {
  const char* s = std::getenv("FFVO_MAX_ISA");
  if (!s || !*s) return kNoCap;
  Isa v;
  if (!parse_isa(s, &v)) {
    std::fprintf(stderr,
                 "ffvo: FFVO_MAX_ISA=%s is not one of "
                 "generic|avx2|avx512|vnni|bf16|neon|neon_dot|neon_fp16; ignored\n", s);
    return kNoCap;
  }
  if (!isa_comparable(v, detected_isa()))
    std::fprintf(stderr, "ffvo: FFVO_MAX_ISA=%s is a level of another architecture; ignored\n", s);
  return own_chain_cap(v);
}

}  // namespace

const CpuFeatures& cpu_features() {
  static const CpuFeatures f = detect();
  return f;
}

bool amx_tiles_permitted() {
#if FFVO_X86
  // Linux keeps AMX tile data disabled until the process asks for it.
  static const bool ok = [] {
    const CpuFeatures& f = cpu_features();
    if (!(f.amx_tile && f.os_avx512)) return false;
    constexpr long kArchReqXcompPerm = 0x1023, kXfeatureXtiledata = 18;
    return syscall(SYS_arch_prctl, kArchReqXcompPerm, kXfeatureXtiledata) == 0;
  }();
  return ok;
#else
  return false;
#endif
}

namespace {
std::atomic<int> g_amx{-1};  // -1: not read from FFVO_AMX yet
}  // namespace

bool amx_allowed() {
  int v = g_amx.load(std::memory_order_relaxed);
  if (v < 0) {
    const char* s = std::getenv("FFVO_AMX");
    v = !(s && *s == '0');
    g_amx.store(v, std::memory_order_relaxed);
  }
  return v != 0;
}

void set_amx_allowed(bool on) { g_amx.store(on ? 1 : 0, std::memory_order_relaxed); }

Isa detected_isa() {
  static const Isa l = level_of(cpu_features());
  return l;
}

Isa active_isa() {
  int c = g_cap.load(std::memory_order_acquire);
  if (c < 0) {
    std::lock_guard<std::mutex> lk(g_mu);
    c = g_cap.load();
    if (c < 0) {
      c = env_cap();
      g_cap.store(c, std::memory_order_release);
    }
  }
  int d = int(detected_isa());
  return Isa(c < d ? c : d);
}

void set_max_isa(Isa cap) {
  const int e = env_cap(), c = own_chain_cap(cap);
  g_cap.store(c < e ? c : e, std::memory_order_release);
}

const char* isa_name(Isa isa) {
  switch (isa) {
    case Isa::Generic: return "generic";
    case Isa::Avx2: return "avx2";
    case Isa::Avx512: return "avx512";
    case Isa::Vnni: return "vnni";
    case Isa::Bf16: return "bf16";
    case Isa::Neon: return "neon";
    case Isa::NeonDot: return "neon_dot";
    case Isa::NeonFp16: return "neon_fp16";
  }
  return "?";
}

bool parse_isa(const std::string& s, Isa* out) {
  static const char* names[kIsaCount] = {"generic", "avx2",  "avx512",   "vnni",
                                         "bf16",    "neon",  "neon_dot", "neon_fp16"};
  for (int i = 0; i < kIsaCount; ++i) {
    if (s == names[i]) { *out = Isa(i); return true; }
  }
  return false;
}

}  // namespace ffvo
