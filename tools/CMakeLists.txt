# tools/: the `ffvo` CLI (one binary, subcommands registered from their own files), the
# synthetic-world generator, and (in Python, never on the inference path) the reference,
# converter checks and training.
#   tools/ffvo/*.cpp       CLI support (flags, progress, run settings) -> library ffvo_cli, also tested
#   tools/ffvo/core/*.cpp  commands that need only runtime + quant + model (vehicle build)
#   tools/ffvo/full/*.cpp  commands that also need the pipeline, postopt, map, viewer or synth:
#                          thin layers that parse flags and call ffvo::Pipeline (pipeline/)
file(GLOB FFVO_CLI_SUPPORT CONFIGURE_DEPENDS ffvo/*.cpp)
list(REMOVE_ITEM FFVO_CLI_SUPPORT ${CMAKE_CURRENT_SOURCE_DIR}/ffvo/main.cpp)
add_library(ffvo_cli STATIC ${FFVO_CLI_SUPPORT})
target_include_directories(ffvo_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/ffvo)
target_compile_definitions(ffvo_cli PUBLIC FFVO_VERSION="${PROJECT_VERSION}")
target_link_libraries(ffvo_cli PUBLIC ffvo_model ffvo_runtime)

file(GLOB FFVO_CLI_CMDS CONFIGURE_DEPENDS ffvo/core/*.cpp)
if(NOT FFVO_RUNTIME_ONLY)
  add_subdirectory(synth)
  file(GLOB FFVO_CLI_FULL CONFIGURE_DEPENDS ffvo/full/*.cpp)
  list(APPEND FFVO_CLI_CMDS ${FFVO_CLI_FULL})
  # tools/ffvo/export/: COLMAP model writer (std + Eigen only), intrinsics and metric scale from
  # the point maps, depth maps, and the bridge from a run folder to them (docs/exports.md).
  file(GLOB FFVO_EXPORT_SRC CONFIGURE_DEPENDS ffvo/export/*.cpp)
  add_library(ffvo_export STATIC ${FFVO_EXPORT_SRC})
  target_include_directories(ffvo_export PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/ffvo/export)
  target_link_libraries(ffvo_export PUBLIC ffvo_postopt ffvo_runtime Eigen3::Eigen PRIVATE ffvo_map ffvo_image_io)
endif()
# Commands are compiled into the executable itself (not a static library) so that their
# self-registering objects are never dropped by the linker.
add_executable(ffvo ffvo/main.cpp ${FFVO_CLI_CMDS})
target_link_libraries(ffvo PRIVATE ffvo_cli ffvo_model_convert ffvo_model ffvo_quant ffvo_runtime)
if(NOT FFVO_RUNTIME_ONLY)
  target_link_libraries(ffvo PRIVATE ffvo_pipeline ffvo_export ffvo_synth ffvo_postopt_sim ffvo_postopt ffvo_map_synthetic ffvo_map
                        ffvo_viewer ${OpenCV_LIBS})
  target_compile_definitions(ffvo PRIVATE FFVO_FULL_BUILD=1)
endif()
install(TARGETS ffvo RUNTIME DESTINATION bin)
