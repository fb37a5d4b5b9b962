# ffvo_runtime: tensors, memory, threads, CPU dispatch, kernels, weight-blob reader.
# Depends on the C++ standard library only (plus pthreads).
file(GLOB FFVO_RUNTIME_SRC CONFIGURE_DEPENDS src/*.cpp kernels/*.cpp)
ffvo_isa_sources(FFVO_RUNTIME_SRC ${FFVO_RUNTIME_SRC})
add_library(ffvo_runtime ${FFVO_RUNTIME_SRC})
target_include_directories(ffvo_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/kernels)
target_link_libraries(ffvo_runtime PUBLIC Threads::Threads)
# A sanitized build's static libraries need the sanitizer runtime wherever they are linked, also
# in a project that find_package(ffvo)s an installed copy (tests/cli/install_consumer.sh).
if(FFVO_SANITIZE)
  target_link_options(ffvo_runtime INTERFACE -fsanitize=address,undefined)
endif()
if(FFVO_TSAN)
  target_link_options(ffvo_runtime INTERFACE -fsanitize=thread)
endif()
