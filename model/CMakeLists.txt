# ffvo_image_io: the product's one PNG / JPEG module and its one bitmap font (image_io*.cpp;
# headers ffvo/model/image_io.h and font5x7.h). libpng and libjpeg only (no OpenCV), and on
# top of the runtime alone, so that the network's input path, the viewer, postopt's plots, the
# synthetic-world generator and the exports share it without linking the network.
add_library(ffvo_image_io src/image_io.cpp src/image_io_write.cpp src/image_io_font5x7.cpp)
target_include_directories(ffvo_image_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffvo_image_io PUBLIC ffvo_runtime PRIVATE PNG::PNG JPEG::JPEG)

# ffvo_model: the pi3 backbone, the FFVO pose decoder, pre-processing: what a vehicle links.
file(GLOB FFVO_MODEL_SRC CONFIGURE_DEPENDS src/*.cpp)
list(FILTER FFVO_MODEL_SRC EXCLUDE REGEX "/(image_io[^/]*|convert|sensitivity)\\.cpp$")
add_library(ffvo_model ${FFVO_MODEL_SRC})
target_include_directories(ffvo_model PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffvo_model PUBLIC ffvo_runtime ffvo_quant ffvo_image_io)

# ffvo_model_convert: the offline side, safetensors checkpoint -> .ffvo blob (`ffvo convert`)
# and the per-layer quantization sensitivity report (`ffvo quantize`, with the synthetic frames
# `ffvo bench` also uses). Kept next to the model whose schema and layers they use, but out of
# ffvo_model, so that a vehicle linking the network does not get the converter.
add_library(ffvo_model_convert src/convert.cpp src/sensitivity.cpp)
target_link_libraries(ffvo_model_convert PUBLIC ffvo_model ffvo_quant ffvo_runtime)
