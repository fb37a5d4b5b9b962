# ffvo_quant: int8 / fp16 / bf16 formats, calibration, safetensors reader, blob writer.
file(GLOB FFVO_QUANT_SRC CONFIGURE_DEPENDS src/*.cpp)
add_library(ffvo_quant ${FFVO_QUANT_SRC})
target_include_directories(ffvo_quant PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffvo_quant PUBLIC ffvo_runtime)
