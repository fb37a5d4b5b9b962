cmake_minimum_required(VERSION 3.20)
project(ffvo VERSION 0.1.0 LANGUAGES C CXX)

# FFVO: monocular driving video -> camera poses and a global 3-D map.
# Libraries, one per folder, dependencies one way:
#   runtime (std only) <- quant <- model          (the vehicle build: FFVO_RUNTIME_ONLY=ON)
#   postopt (Eigen, Ceres), map (Eigen, Open3D), viewer (GL, OSMesa, GLFW), tools (all)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(FFVO_RUNTIME_ONLY "Build only runtime + quant + model (no OpenCV, Open3D, Ceres or GL)" OFF)
option(FFVO_BUILD_TESTS "Build the test suite" ON)
option(FFVO_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(FFVO_SANITIZE "Build with ASan + UBSan" OFF)
option(FFVO_BUILD_FUZZ "libFuzzer targets in fuzz/ (configure with CC=clang CXX=clang++)" OFF)

add_compile_options(-Wall -Wextra)
if(FFVO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
option(FFVO_TSAN "Build with ThreadSanitizer (not together with FFVO_SANITIZE)" OFF)
if(FFVO_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(FfvoIsa)

# Found here, not in the folders, so that their imported targets are visible to every folder
# that links the library (static libraries carry PRIVATE dependencies to their consumers).
find_package(Threads REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)

add_subdirectory(runtime)
add_subdirectory(quant)
add_subdirectory(model)
if(NOT FFVO_RUNTIME_ONLY)
  find_package(Eigen3 REQUIRED NO_MODULE)
  find_package(Ceres REQUIRED)
  find_package(Open3D REQUIRED)
  find_package(glfw3 REQUIRED)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
  add_subdirectory(postopt)
  add_subdirectory(map)
  add_subdirectory(viewer)
endif()
add_subdirectory(tools)

include(FfvoInstall)
if(FFVO_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

if(FFVO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FFVO_BUILD_BENCH AND NOT FFVO_RUNTIME_ONLY)
  add_subdirectory(bench)
endif()
