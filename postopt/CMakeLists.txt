# ffvo_postopt: trajectories and their metrics, chunks, Sim(3) alignment, loop closure, pose graph.
file(GLOB FFVO_POSTOPT_SRC CONFIGURE_DEPENDS src/*.cpp)
list(FILTER FFVO_POSTOPT_SRC EXCLUDE REGEX "/kitti_sim\\.cpp$")
add_library(ffvo_postopt ${FFVO_POSTOPT_SRC})
target_include_directories(ffvo_postopt PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffvo_postopt PUBLIC ffvo_runtime Eigen3::Eigen PRIVATE Ceres::ceres ffvo_image_io)

# ffvo_postopt_sim: simulated network outputs along a real trajectory (kitti_sim.cpp), the
# back end's test input (`ffvo simulate`, the postopt tests). A generator, not part of the back
# end: its own target keeps it out of what a product linking ffvo_postopt gets, and it stays here,
# next to the chunk and trajectory types it fills (header ffvo/postopt/kitti_sim.h).
add_library(ffvo_postopt_sim src/kitti_sim.cpp)
target_link_libraries(ffvo_postopt_sim PUBLIC ffvo_postopt ffvo_runtime Eigen3::Eigen)
