# `cmake --install` gives a usable package: headers, static libraries, the ffvo binary, and a
# CMake config so that another project can `find_package(ffvo)` and link ffvo::ffvo_model etc.
include(CMakePackageConfigHelpers)
include(GNUInstallDirs)

set(FFVO_INSTALL_LIBS ffvo_runtime ffvo_quant ffvo_image_io ffvo_model ffvo_model_convert)
set(FFVO_INSTALL_HEADER_DIRS runtime/include quant/include model/include)
if(NOT FFVO_RUNTIME_ONLY)
  list(APPEND FFVO_INSTALL_LIBS ffvo_pipeline ffvo_postopt ffvo_postopt_sim ffvo_map_lod ffvo_map ffvo_map_synthetic ffvo_viewer ffvo_synth)
  list(APPEND FFVO_INSTALL_HEADER_DIRS pipeline/include postopt/include map/include viewer/include tools/synth/include)
endif()

install(TARGETS ${FFVO_INSTALL_LIBS} EXPORT ffvoTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(d ${FFVO_INSTALL_HEADER_DIRS})
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/${d}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(EXPORT ffvoTargets NAMESPACE ffvo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ffvo)

set(FFVO_CONFIG_RUNTIME_ONLY ${FFVO_RUNTIME_ONLY})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/ffvoConfig.cmake.in
  ${CMAKE_BINARY_DIR}/ffvoConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ffvo)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/ffvoConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/ffvoConfig.cmake ${CMAKE_BINARY_DIR}/ffvoConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ffvo)
