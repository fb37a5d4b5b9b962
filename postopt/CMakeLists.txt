# ffvo_postopt: trajectories and their metrics, chunks, Sim(3) alignment, loop closure, pose graph.
file(GLOB FFVO_POSTOPT_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(ffvo_postopt ${FFVO_POSTOPT_SRC})
target_include_directories(ffvo_postopt PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffvo_postopt PUBLIC ffvo_runtime Eigen3::Eigen PRIVATE Ceres::ceres PNG::PNG)
