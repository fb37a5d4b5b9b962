# libFuzzer targets for the untrusted-input readers: the .ffvo blob, safetensors, JSON, the
# KITTI/TUM/EuRoC trajectory files, the CLI's image input path (PNG/JPEG decode, size rule,
# resize; KITTI times.txt / TUM rgb.txt frame folders), the .ffc chunk files, the JSON schema
# readers (chunks/manifest.json, the model config), PLY/PCD clouds (ffvo render --cloud, through
# Open3D), LOD folders (ffvo render --lod) and video files (the frame source through
# OpenCV/FFmpeg). How to run them, the seed corpora and the runs: docs/hardening.md. CI builds
# them all and replays every committed corpus fuzz/corpus_<name> (tools/ci/fuzz_replay.sh, from
# .ci/run).
# Not part of the default build. To use: configure with clang,
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DFFVO_RUNTIME_ONLY=ON -DFFVO_BUILD_FUZZ=ON
# (the top-level CMakeLists.txt has: if(FFVO_BUILD_FUZZ) add_subdirectory(fuzz) endif())
#   cmake --build build-fuzz --target fuzz_all          # or one target, e.g. fuzz_chunk_file
#   build-fuzz/fuzz/fuzz_blob -max_total_time=60 -max_len=65536 fuzz/corpus_blob
# The reader sources are compiled into each target with coverage instrumentation and
# ASan + UBSan, rather than linked from the (uninstrumented) libraries. Open3D, OpenCV, FFmpeg,
# libpng and libjpeg are the system's, uninstrumented.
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

ffvo_fuzz_target(fuzz_blob fuzz_blob.cpp ${FFVO_FUZZ_RUNTIME} ${R}/atomic_file.cpp ${Q}/blob_writer.cpp)
ffvo_fuzz_target(fuzz_safetensors fuzz_safetensors.cpp ${FFVO_FUZZ_RUNTIME}
                 ${Q}/safetensors.cpp ${Q}/formats.cpp)
ffvo_fuzz_target(fuzz_json fuzz_json.cpp ${FFVO_FUZZ_RUNTIME})
# The LOD folder reader (`ffvo render --lod`): standard library + runtime only, like ffvo_map_lod.
ffvo_fuzz_target(fuzz_lod fuzz_lod.cpp ${FFVO_FUZZ_RUNTIME} ${CMAKE_SOURCE_DIR}/map/src/lod_format.cpp
                 ${CMAKE_SOURCE_DIR}/map/src/lod_octree.cpp)
target_include_directories(fuzz_lod PRIVATE ${CMAKE_SOURCE_DIR}/map/include)

# The CLI's input path and the trajectory files. libpng / libjpeg themselves are the system's
# (not instrumented): the fuzzer covers our use of them, and ASan still sees our buffers.
set(M ${CMAKE_SOURCE_DIR}/model/src)
set(T ${CMAKE_SOURCE_DIR}/tools/ffvo)
set(FS ${CMAKE_SOURCE_DIR}/pipeline/src)  # the frame sources
ffvo_fuzz_target(fuzz_image fuzz_image.cpp ${FFVO_FUZZ_RUNTIME} ${R}/atomic_file.cpp
                 ${R}/resize.cpp ${M}/image_io.cpp ${M}/preprocess.cpp)
ffvo_fuzz_target(fuzz_frame_source fuzz_frame_source.cpp ${FFVO_FUZZ_RUNTIME} ${R}/atomic_file.cpp
                 ${M}/image_io.cpp ${M}/image_io_write.cpp ${FS}/frame_source.cpp
                 ${FS}/video_source_none.cpp)
foreach(t fuzz_image fuzz_frame_source)
  target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR}/model/include ${CMAKE_SOURCE_DIR}/pipeline/include ${T})
  target_link_libraries(${t} PRIVATE PNG::PNG JPEG::JPEG)
endforeach()

# The trajectory readers, the chunk files and the cloud reader need Eigen's headers, the cloud
# reader Open3D and the video source OpenCV: a runtime-only configure looks for none of them.
if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 REQUIRED NO_MODULE)
endif()
ffvo_fuzz_target(fuzz_trajectory fuzz_trajectory.cpp ${FFVO_FUZZ_RUNTIME} ${R}/atomic_file.cpp
                 ${CMAKE_SOURCE_DIR}/postopt/src/trajectory_io.cpp)
target_include_directories(fuzz_trajectory PRIVATE ${CMAKE_SOURCE_DIR}/postopt/include)
target_link_libraries(fuzz_trajectory PRIVATE Eigen3::Eigen)

# The chunk folder: .ffc files, and the JSON schema readers (chunks/manifest.json, model config).
set(P ${CMAKE_SOURCE_DIR}/postopt/src)
ffvo_fuzz_target(fuzz_chunk_file fuzz_chunk_file.cpp ${FFVO_FUZZ_RUNTIME} ${R}/atomic_file.cpp
                 ${P}/chunk_file.cpp ${P}/chunk_store.cpp)
ffvo_fuzz_target(fuzz_manifest fuzz_manifest.cpp ${FFVO_FUZZ_RUNTIME} ${R}/atomic_file.cpp
                 ${P}/chunk_file.cpp ${P}/chunk_store.cpp ${M}/config.cpp)
foreach(t fuzz_chunk_file fuzz_manifest)
  target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR}/postopt/include ${CMAKE_SOURCE_DIR}/model/include)
  target_link_libraries(${t} PRIVATE Eigen3::Eigen)
endforeach()

# PLY / PCD through Open3D (`ffvo render --cloud`): our cloud_io.cpp instrumented, Open3D not.
if(NOT TARGET Open3D::Open3D)
  find_package(Open3D REQUIRED)
endif()
set(MP ${CMAKE_SOURCE_DIR}/map/src)
ffvo_fuzz_target(fuzz_cloud fuzz_cloud.cpp ${FFVO_FUZZ_RUNTIME} ${R}/atomic_file.cpp
                 ${MP}/cloud_io.cpp ${MP}/ply_types.cpp ${MP}/cloud.cpp)
target_include_directories(fuzz_cloud PRIVATE ${CMAKE_SOURCE_DIR}/map/include)
target_link_libraries(fuzz_cloud PRIVATE Eigen3::Eigen Open3D::Open3D)

# Video files through the frame source and OpenCV's FFmpeg backend (`ffvo run drive.mp4`).
if(NOT OpenCV_FOUND)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio)
endif()
ffvo_fuzz_target(fuzz_video fuzz_video.cpp ${FFVO_FUZZ_RUNTIME} ${R}/atomic_file.cpp
                 ${M}/image_io.cpp ${FS}/frame_source.cpp ${FS}/video_source_opencv.cpp)
target_include_directories(fuzz_video PRIVATE ${CMAKE_SOURCE_DIR}/model/include ${CMAKE_SOURCE_DIR}/pipeline/include ${T} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(fuzz_video PRIVATE PNG::PNG JPEG::JPEG ${OpenCV_LIBS})

# Every target, for the CI replay (tools/ci/fuzz_replay.sh builds this one).
add_custom_target(fuzz_all DEPENDS fuzz_blob fuzz_safetensors fuzz_json fuzz_trajectory fuzz_image
                  fuzz_frame_source fuzz_chunk_file fuzz_manifest fuzz_cloud fuzz_video fuzz_lod)
