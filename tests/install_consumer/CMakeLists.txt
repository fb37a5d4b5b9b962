# A tiny project that uses an installed ffvo through find_package (tests/cli/install_consumer.sh).
cmake_minimum_required(VERSION 3.20)
project(ffvo_consumer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(ffvo REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ffvo::ffvo_model)
# The full build's facade (docs/pipeline_api.md): a complete minimal program.
if(TARGET ffvo::ffvo_pipeline)
  add_executable(pipeline_consumer pipeline_consumer.cpp)
  target_link_libraries(pipeline_consumer PRIVATE ffvo::ffvo_pipeline)
endif()
