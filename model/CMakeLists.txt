# ffvo_model: the pi3 backbone, the FFVO pose decoder, pre-processing.
# Image decoding uses libpng and libjpeg only (no OpenCV), so a vehicle build stays small.
file(GLOB FFVO_MODEL_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(ffvo_model ${FFVO_MODEL_SRC})
target_include_directories(ffvo_model PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffvo_model PUBLIC ffvo_runtime ffvo_quant PRIVATE PNG::PNG JPEG::JPEG)
