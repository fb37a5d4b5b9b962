# ffvo_viewer: one OpenGL 3.3 core renderer, two backends (OSMesa offscreen, GLFW window).
# Every GL entry point is loaded through the backend's proc-address call (gl_functions.cpp),
# so libOSMesa and the system libGL can share one binary. OSMesa is linked by plain path and
# last, as spec/deps.md explains.
find_library(FFVO_OSMESA_LIB NAMES OSMesa REQUIRED)
file(GLOB FFVO_VIEWER_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(ffvo_viewer ${FFVO_VIEWER_SRC})
target_include_directories(ffvo_viewer PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
# ffvo_map_lod (std + runtime only): the level-of-detail octree the viewer reads node by node.
target_link_libraries(ffvo_viewer PUBLIC ffvo_runtime ffvo_image_io ffvo_map_lod PRIVATE glfw ${FFVO_OSMESA_LIB})
