# ffvo_map: point-map fusion into a global cloud (hashed voxel grid), PLY/PCD through Open3D.
# Open3D headers stay inside this library's .cpp files (they clash with GL headers).
file(GLOB FFVO_MAP_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(ffvo_map ${FFVO_MAP_SRC})
target_include_directories(ffvo_map PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffvo_map PUBLIC ffvo_runtime Eigen3::Eigen PRIVATE Open3D::Open3D)
