# A tiny project that uses an installed ffvo through find_package (tests/cli/install_consumer.sh).
cmake_minimum_required(VERSION 3.20)
project(ffvo_consumer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(ffvo REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ffvo::ffvo_model)
