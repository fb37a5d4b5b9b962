# tools/: the `ffvo` CLI (one binary, subcommands registered from their own files), the
# synthetic-world generator, and (in Python, never on the inference path) the reference,
# converter checks and training.
#   tools/ffvo/core/*.cpp  commands that need only runtime + quant + model (vehicle build)
#   tools/ffvo/full/*.cpp  commands that also need postopt, map, viewer or synth
file(GLOB FFVO_CLI_CORE CONFIGURE_DEPENDS ffvo/*.cpp ffvo/core/*.cpp)
set(FFVO_CLI_SRC ${FFVO_CLI_CORE})
if(NOT FFVO_RUNTIME_ONLY)
  add_subdirectory(synth)
  file(GLOB FFVO_CLI_FULL CONFIGURE_DEPENDS ffvo/full/*.cpp)
  list(APPEND FFVO_CLI_SRC ${FFVO_CLI_FULL})
endif()
add_executable(ffvo ${FFVO_CLI_SRC})
target_include_directories(ffvo PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/ffvo)
target_compile_definitions(ffvo PRIVATE FFVO_VERSION="${PROJECT_VERSION}")
target_link_libraries(ffvo PRIVATE ffvo_model ffvo_quant ffvo_runtime)
if(NOT FFVO_RUNTIME_ONLY)
  target_link_libraries(ffvo PRIVATE ffvo_synth ffvo_postopt ffvo_map ffvo_viewer)
  target_compile_definitions(ffvo PRIVATE FFVO_FULL_BUILD=1)
endif()
