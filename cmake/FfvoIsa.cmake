# Per-ISA translation units: a kernel file's name says which instructions it may use, and only
# that file is compiled with those flags. The library itself is baseline x86-64 (or aarch64);
# runtime/src/cpu.cpp picks the kernels once at start-up from cpuid + xgetbv.
#   *_avx2.cpp    AVX2 + FMA + F16C
#   *_avx512.cpp  AVX-512 F/BW/VL/DQ + FMA + F16C
#   *_vnni.cpp    the above + AVX512-VNNI
#   *_bf16.cpp    the above + AVX512-VNNI + AVX512-BF16
#   *_neon.cpp    aarch64 NEON (+dotprod, +fp16 where named *_neon_dot.cpp / *_neon_fp16.cpp)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set(FFVO_ARCH_X86 ON)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  set(FFVO_ARCH_ARM64 ON)
endif()

set(FFVO_FLAGS_AVX2   -mavx2 -mfma -mf16c)
# GCC 12's own avx512fintrin.h trips -W(maybe-)uninitialized through _mm*_undefined_*()
# (a known false positive inside the compiler's headers), so it is silenced for these files only.
set(FFVO_FLAGS_AVX512 -mavx2 -mfma -mf16c -mavx512f -mavx512bw -mavx512vl -mavx512dq
    -Wno-maybe-uninitialized -Wno-uninitialized)
set(FFVO_FLAGS_VNNI   ${FFVO_FLAGS_AVX512} -mavx512vnni)
set(FFVO_FLAGS_BF16   ${FFVO_FLAGS_VNNI} -mavx512bf16)

# ffvo_isa_sources(<out-var> <file>...): drops files for another architecture and sets the
# per-file ISA flags.
function(ffvo_isa_sources out)
  set(kept)
  foreach(f ${ARGN})
    get_filename_component(n ${f} NAME_WE)
    if(n MATCHES "_(avx2|avx512|vnni|bf16)$")
      if(NOT FFVO_ARCH_X86)
        continue()
      endif()
      string(TOUPPER ${CMAKE_MATCH_1} isa)
      set_source_files_properties(${f} PROPERTIES COMPILE_OPTIONS "${FFVO_FLAGS_${isa}}")
    elseif(n MATCHES "_neon(_dot|_fp16)?$")
      if(NOT FFVO_ARCH_ARM64)
        continue()
      endif()
      if(CMAKE_MATCH_1 STREQUAL "_dot")
        set_source_files_properties(${f} PROPERTIES COMPILE_OPTIONS "-march=armv8.2-a+dotprod")
      elseif(CMAKE_MATCH_1 STREQUAL "_fp16")
        set_source_files_properties(${f} PROPERTIES COMPILE_OPTIONS "-march=armv8.2-a+fp16")
      endif()
    endif()
    list(APPEND kept ${f})
  endforeach()
  set(${out} ${kept} PARENT_SCOPE)
endfunction()
