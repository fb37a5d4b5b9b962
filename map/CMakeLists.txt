# ffvo_map: point-map fusion into a global cloud (hashed voxel grid), PLY/PCD through Open3D.
# Open3D headers stay inside this library's .cpp files (they clash with GL headers).
file(GLOB FFVO_MAP_SRC CONFIGURE_DEPENDS src/*.cpp)
list(FILTER FFVO_MAP_SRC EXCLUDE REGEX "/synthetic_[^/]*\\.cpp$")
list(FILTER FFVO_MAP_SRC EXCLUDE REGEX "/lod_(format|octree|builder|tree_build|temp_file)\\.cpp$")
add_library(ffvo_map ${FFVO_MAP_SRC})
target_include_directories(ffvo_map PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffvo_map PUBLIC ffvo_map_lod ffvo_runtime Eigen3::Eigen PRIVATE Open3D::Open3D)

# ffvo_map_lod: the level-of-detail octree on disk (ffvo/map/lod_octree.h), its reader and
# builder. Standard library + runtime only, so the viewer reads LOD folders without Eigen or
# Open3D; ffvo_map adds the Cloud / PLY front ends (lod_cloud.cpp).
add_library(ffvo_map_lod src/lod_format.cpp src/lod_octree.cpp src/lod_builder.cpp
            src/lod_tree_build.cpp src/lod_temp_file.cpp)
target_include_directories(ffvo_map_lod PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffvo_map_lod PUBLIC ffvo_runtime)

# ffvo_map_synthetic: known geometry ray-cast into point maps and a street-like cloud
# (synthetic_*.cpp), the ground truth of the fusion tests and `ffvo render`'s demo clouds.
# Generators, not part of the map: their own target keeps them out of what a product linking
# ffvo_map gets, and they stay here, next to the Cloud and PointMap types they fill (headers
# ffvo/map/synthetic_*.h). Eigen only, no Open3D.
add_library(ffvo_map_synthetic src/synthetic_cloud.cpp src/synthetic_scene.cpp)
target_link_libraries(ffvo_map_synthetic PUBLIC ffvo_map ffvo_runtime Eigen3::Eigen)
