# The `ffvo` Python package (docs/python.md): a pybind11 module, ffvo._ffvo, over ffvo::Pipeline
# and ffvo::model::Model, plus the pure-Python ffvo/__init__.py. Two ways in:
#   - in-tree (FFVO_BUILD_PYTHON=ON): Debian's python3-pybind11 and /usr/bin/python3 (where
#     python3-numpy lives); the package is laid out in <build>/python, so PYTHONPATH=<build>/python
#     imports it (the ctest entry python_bindings does so).
#   - `pip install .` (pyproject.toml, scikit-build-core): PyPI's pybind11 and the venv's Python;
#     only the module's targets are built and only the component "python" is installed.
if(NOT SKBUILD AND NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  # A pyenv or other interpreter first on PATH has no numpy or pytest from Debian: without this
  # the module could be built for an interpreter that cannot run its tests.
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
if(NOT TARGET ffvo_pipeline OR FFVO_SANITIZE OR FFVO_TSAN)
  # A module of sanitizer-instrumented libraries does not load into an uninstrumented python.
  message(WARNING "FFVO_BUILD_PYTHON ignored: the module needs the full build (not FFVO_RUNTIME_ONLY) "
                  "without sanitizers")
  return()
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "FFVO_BUILD_PYTHON: pybind11 not found (Debian: apt-get install python3-pybind11; "
                      "or pip install: pyproject.toml brings it)")
endif()

# NO_EXTRAS: no link-time optimisation (it would only cover these few files, none of the
# libraries, and costs a serial LTO pass); stripped as pybind11 would in release builds.
pybind11_add_module(_ffvo MODULE NO_EXTRAS src/module.cpp src/arrays.cpp src/model_bindings.cpp
                    src/pipeline_bindings.cpp src/pipeline_results.cpp)
if(NOT CMAKE_BUILD_TYPE MATCHES "^(Debug|RelWithDebInfo)$")
  pybind11_strip(_ffvo)
endif()
target_link_libraries(_ffvo PRIVATE ffvo_pipeline ffvo_model ffvo_image_io ffvo_postopt ffvo_map ffvo_runtime
                      Eigen3::Eigen)
target_compile_definitions(_ffvo PRIVATE FFVO_VERSION="${PROJECT_VERSION}")

# In-tree layout: <build>/python/ffvo/{__init__.py,_ffvo*.so}.
set(FFVO_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/ffvo)
set_target_properties(_ffvo PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${FFVO_PYTHON_PACKAGE_DIR})
configure_file(ffvo/__init__.py ${FFVO_PYTHON_PACKAGE_DIR}/__init__.py COPYONLY)
# What tests/CMakeLists.txt needs to run the package's tests (the interpreter and PYTHONPATH).
set(FFVO_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "")
set(FFVO_PYTHON_PATH ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "")

# pip install: scikit-build-core installs into the wheel's platlib; __init__.py comes from
# pyproject.toml's wheel.packages.
install(TARGETS _ffvo LIBRARY DESTINATION ffvo COMPONENT python)
