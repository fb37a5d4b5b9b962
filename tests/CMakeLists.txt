# One gtest executable per area (tests/<area>/*.cpp -> test_<area>), so that a test binary
# links only the libraries its area needs. ctest runs each binary whole; the runtime and
# model suites run once per ISA level this machine has (FFVO_MAX_ISA caps the dispatch).
find_package(GTest REQUIRED)

set(FFVO_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
get_filename_component(FFVO_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared ABSOLUTE)

# Suites run once per ISA level get a main() that skips a level above the CPU's (exit 77).
set(FFVO_PER_ISA_AREAS runtime model)
function(ffvo_add_test_area area)
  file(GLOB src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(NOT src)
    return()
  endif()
  if(area IN_LIST FFVO_PER_ISA_AREAS)
    add_executable(test_${area} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/common/isa_test_main.cpp)
    target_link_libraries(test_${area} PRIVATE ${ARGN} GTest::gtest)
  else()
    add_executable(test_${area} ${src})
    target_link_libraries(test_${area} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  endif()
  target_compile_definitions(test_${area} PRIVATE
    FFVO_TEST_DATA="${FFVO_TEST_DATA}" FFVO_SHARED_DIR="${FFVO_SHARED_DIR}"
    FFVO_SOURCE_DIR="${CMAKE_SOURCE_DIR}" FFVO_BINARY_DIR="${CMAKE_BINARY_DIR}")
  target_include_directories(test_${area} PRIVATE ${CMAKE_SOURCE_DIR}/runtime/src
                             ${CMAKE_SOURCE_DIR}/runtime/kernels)
endfunction()

# ISA levels to run the kernel-bearing suites at; a level above what the CPU has is reported
# as skipped by ctest (tests/common/isa_test_main.cpp exits 77), and each log names the level run.
if(FFVO_ARCH_ARM64)
  set(FFVO_TEST_ISAS generic neon neon_dot neon_fp16)
else()
  set(FFVO_TEST_ISAS generic avx2 avx512 vnni bf16)
endif()
function(ffvo_test_per_isa area)
  if(NOT TARGET test_${area})
    return()
  endif()
  foreach(isa ${FFVO_TEST_ISAS})
    add_test(NAME ${area}_isa_${isa} COMMAND test_${area})
    set_tests_properties(${area}_isa_${isa} PROPERTIES ENVIRONMENT "FFVO_MAX_ISA=${isa}"
                         SKIP_RETURN_CODE 77)
  endforeach()
  # The top x86 level once more without AMX, so that the vdpbf16ps / VNNI kernels it replaces
  # on AMX CPUs stay tested there too.
  if(NOT FFVO_ARCH_ARM64)
    add_test(NAME ${area}_isa_bf16_noamx COMMAND test_${area})
    set_tests_properties(${area}_isa_bf16_noamx PROPERTIES ENVIRONMENT "FFVO_MAX_ISA=bf16;FFVO_AMX=0"
                         SKIP_RETURN_CODE 77)
  endif()
endfunction()

# No per-ISA object may define a weak symbol (issue 15 §0; tests/lint/check_isa_symbols.sh).
# Every build type runs it: which inline code stays out of line depends on -O and sanitizers.
add_test(NAME isa_symbols COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lint/check_isa_symbols.sh
         $<TARGET_FILE:ffvo_runtime> $<TARGET_FILE:ffvo_quant> $<TARGET_FILE:ffvo_model>)
set_tests_properties(isa_symbols PROPERTIES ENVIRONMENT "NM=${CMAKE_NM}")

ffvo_add_test_area(runtime ffvo_runtime)
ffvo_test_per_isa(runtime)
ffvo_add_test_area(quant ffvo_quant ffvo_runtime)
if(TARGET test_quant)
  add_test(NAME quant COMMAND test_quant)
endif()
ffvo_add_test_area(model ffvo_model_convert ffvo_model ffvo_quant ffvo_runtime)
ffvo_test_per_isa(model)

if(NOT FFVO_RUNTIME_ONLY)
  foreach(area postopt map viewer synth tools pipeline)
    set(libs ffvo_runtime)
    if(area STREQUAL "postopt")
      list(APPEND libs ffvo_postopt_sim ffvo_postopt)
    elseif(area STREQUAL "map")
      list(APPEND libs ffvo_map_synthetic ffvo_map)
    elseif(area STREQUAL "viewer")
      list(APPEND libs ffvo_viewer)
    elseif(area STREQUAL "synth")
      list(APPEND libs ffvo_synth ffvo_viewer)
    elseif(area STREQUAL "pipeline")
      list(APPEND libs ffvo_pipeline ffvo_postopt ffvo_map ffvo_model ffvo_quant)
    elseif(area STREQUAL "tools")
      list(APPEND libs ffvo_pipeline ffvo_cli ffvo_export ffvo_postopt ffvo_map ffvo_viewer ffvo_synth ffvo_model ffvo_quant)
    endif()
    ffvo_add_test_area(${area} ${libs})
    if(TARGET test_${area} AND area STREQUAL "viewer")
      # The GLFW window tests on their own entry: under ASan they run without leak detection
      # (below), the offscreen tests keep it.
      add_test(NAME viewer COMMAND test_viewer --gtest_filter=-Window.*)
      add_test(NAME viewer_window COMMAND test_viewer --gtest_filter=Window.*)
    elseif(TARGET test_${area})
      add_test(NAME ${area} COMMAND test_${area})
    endif()
  endforeach()
  # Tests that drive the ffvo binary itself (end-to-end, bad input, resume) are shell
  # scripts in tests/cli/, each run as its own ctest entry.
  file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
  foreach(t ${cli_tests})
    get_filename_component(n ${t} NAME_WE)
    add_test(NAME cli_${n} COMMAND bash ${t} $<TARGET_FILE:ffvo> ${FFVO_SHARED_DIR})
    # 77: the script needs ../shared and this clone has none (tests/common/needs_shared.sh).
    set_tests_properties(cli_${n} PROPERTIES SKIP_RETURN_CODE 77)
  endforeach()
  # The evaluations that run the shipped network over whole drives (hundreds of frames, 30-100 s
  # in Release, 3-9 min each under ASan) carry the label long_e2e: the sanitizer stage leaves them
  # out (tools/ci/sanitizers.sh), since every command they chain (synth, run, postopt, eval) also
  # runs under ASan in the shorter cli_* tests; the README's test command runs them all.
  foreach(t cli_loops_rendered cli_fleet_ray cli_eval_real)
    if(TEST ${t})
      set_tests_properties(${t} PROPERTIES LABELS long_e2e)
    endif()
  endforeach()
endif()

# Under ASan, the two tests that open a GLFW window run without LeakSanitizer: the GL driver that
# GLFW loads under Xvfb (Mesa's GLX/DRI) leaks 112 bytes in 2 allocations and is unloaded before
# the exit-time report, so its frames show as <unknown module> and no suppression can name them
# (docs/hardening.md). Address and UB checks stay on; every other test keeps leak detection.
if(FFVO_SANITIZE AND NOT FFVO_RUNTIME_ONLY)
  # The options of the configuring environment (tools/ci/sanitizers.sh exports them before cmake)
  # with leak detection turned off: ASan takes the last value of a repeated flag.
  set(no_leaks "ASAN_OPTIONS=$ENV{ASAN_OPTIONS}:detect_leaks=0")
  foreach(t viewer_window cli_render_view_window)
    if(TEST ${t})
      set_tests_properties(${t} PROPERTIES ENVIRONMENT "${no_leaks}")
    endif()
  endforeach()
endif()

# The Python package (FFVO_BUILD_PYTHON=ON): pytest on tests/python against the in-tree package,
# the shipped model and the ffvo binary (docs/python.md).
if(TARGET _ffvo)
  execute_process(COMMAND ${FFVO_PYTHON_EXECUTABLE} -c "import numpy, pytest" RESULT_VARIABLE py_ok
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT py_ok EQUAL 0)
    message(FATAL_ERROR "python_bindings: ${FFVO_PYTHON_EXECUTABLE} lacks numpy or pytest "
                        "(Debian: apt-get install python3-numpy python3-pytest)")
  endif()
  add_test(NAME python_bindings COMMAND ${FFVO_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_bindings PROPERTIES ENVIRONMENT
    "PYTHONPATH=${FFVO_PYTHON_PATH};FFVO_BIN=$<TARGET_FILE:ffvo>;FFVO_SOURCE_DIR=${CMAKE_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endif()
