# libFuzzer targets for the untrusted-input readers: the .ffvo blob, safetensors and JSON.
# Not part of the default build. To use: configure with clang,
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DFFVO_RUNTIME_ONLY=ON -DFFVO_BUILD_FUZZ=ON
# (after the top-level CMakeLists.txt has: if(FFVO_BUILD_FUZZ) add_subdirectory(fuzz) endif())
#   cmake --build build-fuzz --target fuzz_blob fuzz_safetensors fuzz_json
#   build-fuzz/fuzz/fuzz_blob -max_total_time=60 fuzz/corpus_blob
# The reader sources are compiled into each target with coverage instrumentation and
# ASan + UBSan, rather than linked from the (uninstrumented) libraries.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "fuzz/ needs clang (libFuzzer): CC=clang CXX=clang++")
endif()

set(FFVO_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g -O1)
set(R ${CMAKE_SOURCE_DIR}/runtime/src)
set(FFVO_FUZZ_RUNTIME ${R}/blob.cpp ${R}/blob_format.cpp ${R}/json.cpp ${R}/crc32c.cpp
    ${R}/mapped_file.cpp ${R}/cpu.cpp ${R}/tensor.cpp ${R}/thread_pool.cpp)
if(FFVO_ARCH_X86)
  list(APPEND FFVO_FUZZ_RUNTIME ${R}/crc32c_avx2.cpp)
  set_source_files_properties(${R}/crc32c_avx2.cpp PROPERTIES COMPILE_OPTIONS "${FFVO_FLAGS_AVX2}")
endif()
set(Q ${CMAKE_SOURCE_DIR}/quant/src)

function(ffvo_fuzz_target name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/runtime/include
                             ${CMAKE_SOURCE_DIR}/quant/include ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${FFVO_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${FFVO_FUZZ_FLAGS})
  target_link_libraries(${name} PRIVATE Threads::Threads)
endfunction()

ffvo_fuzz_target(fuzz_blob fuzz_blob.cpp ${FFVO_FUZZ_RUNTIME})
ffvo_fuzz_target(fuzz_safetensors fuzz_safetensors.cpp ${FFVO_FUZZ_RUNTIME}
                 ${Q}/safetensors.cpp ${Q}/formats.cpp)
ffvo_fuzz_target(fuzz_json fuzz_json.cpp ${FFVO_FUZZ_RUNTIME})
