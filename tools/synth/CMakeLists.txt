# ffvo_synth: procedural driving worlds rendered through the viewer's offscreen backend
# (docs/synth.md). The product's PNG module (ffvo_image_io) writes the KITTI-like image, depth
# and sky-mask files.
file(GLOB FFVO_SYNTH_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(ffvo_synth ${FFVO_SYNTH_SRC})
target_include_directories(ffvo_synth PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffvo_synth PUBLIC ffvo_viewer ffvo_runtime Eigen3::Eigen PRIVATE ffvo_image_io Threads::Threads)
