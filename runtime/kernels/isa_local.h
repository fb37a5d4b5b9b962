// Internal: what a per-ISA translation unit (*_avx2.cpp, *_avx512.cpp, *_vnni.cpp, *_bf16.cpp,
// *_neon*.cpp) needs beyond intrinsics, all with internal linkage.
//
// Why: such a file is compiled with its ISA's flags. Any inline function or template with
// external linkage that it instantiates (std::vector<uint8_t>, std::min<long>, std::exp(float),
// a project header's inline helper) is emitted there as a weak symbol compiled with those flags,
// and the linker may keep that copy for the whole program, generic callers included: an AVX-512
// std::vector::_M_fill_assign took SIGILL on an AVX2-only CPU (issue 15 §0). So per-ISA files use
// only intrinsics, C library functions and what is defined here (an anonymous namespace: every
// translation unit gets its own copy); tests/tools/check_isa_symbols.sh fails the build's tests
// if a per-ISA object defines any weak symbol.
#pragma once
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

namespace ffvo {
namespace isa_local {

// Defined in runtime/src/isa_local.cpp (generic code): throws std::bad_alloc.
[[noreturn]] void throw_bad_alloc(size_t bytes);

namespace {

template <class T>
inline T imin(T a, T b) { return b < a ? b : a; }
template <class T>
inline T imax(T a, T b) { return a < b ? b : a; }

// 64-byte aligned scratch, grown on demand; malloc-based so that it instantiates nothing from
// the standard library. On exhaustion it throws std::bad_alloc from a generic file (a throw
// written here would instantiate std::bad_alloc's inline members in this one).
struct AlignedBuf {
  void* p = nullptr;
  size_t bytes = 0;
  AlignedBuf() = default;
  AlignedBuf(const AlignedBuf&) = delete;
  AlignedBuf& operator=(const AlignedBuf&) = delete;
  ~AlignedBuf() { free(p); }
  template <class T>
  T* get(size_t n) {
    const size_t need = ((n * sizeof(T)) + 63) & ~size_t(63);
    if (need > bytes) {
      free(p);
      p = aligned_alloc(64, need ? need : 64);
      if (!p) throw_bad_alloc(need);
      bytes = need;
    }
    return static_cast<T*>(p);
  }
};

// n default-constructed T, freed on scope exit (the per-thread scratch of a kernel call).
template <class T>
struct ScopedArray {
  T* p;
  explicit ScopedArray(size_t n) : p(new T[n ? n : 1]) {}  // ::operator new[] is not inline
  ScopedArray(const ScopedArray&) = delete;
  ScopedArray& operator=(const ScopedArray&) = delete;
  ~ScopedArray() { delete[] p; }
  T& operator[](size_t i) { return p[i]; }
};

}  // namespace
}  // namespace isa_local
}  // namespace ffvo
