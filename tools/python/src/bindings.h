// The parts of the ffvo._ffvo module, one file each (module.cpp assembles them).
#pragma once
#include <pybind11/pybind11.h>

#include <string>

namespace ffvo::python {

// A str or os.PathLike argument as a path string (os.fspath; TypeError for anything else).
inline std::string fspath(const pybind11::object& p) {
  return pybind11::module_::import("os").attr("fspath")(p).cast<std::string>();
}

void bind_model(pybind11::module_& m);     // ffvo.Model (model_bindings.cpp)
void bind_pipeline(pybind11::module_& m);  // ffvo.Pipeline (pipeline_bindings.cpp)

}  // namespace ffvo::python
