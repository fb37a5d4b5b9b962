# ffvo_runtime: tensors, memory, threads, CPU dispatch, kernels, weight-blob reader.
# Depends on the C++ standard library only (plus pthreads).
file(GLOB FFVO_RUNTIME_SRC CONFIGURE_DEPENDS src/*.cpp kernels/*.cpp)
ffvo_isa_sources(FFVO_RUNTIME_SRC ${FFVO_RUNTIME_SRC})
add_library(ffvo_runtime ${FFVO_RUNTIME_SRC})
target_include_directories(ffvo_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/kernels)
target_link_libraries(ffvo_runtime PUBLIC Threads::Threads)
