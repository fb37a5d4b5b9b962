// ffvo._ffvo: the compiled half of the `ffvo` Python package (tools/python/ffvo/__init__.py re-exports
// it). Every ffvo::Error becomes ffvo.Error (a RuntimeError) with the C++ message, so a bad file
// or a bad frame reads the same as on the command line.
#include <pybind11/pybind11.h>

#include "arrays.h"
#include "bindings.h"
#include "ffvo/model/image_io.h"
#include "ffvo/runtime/error.h"

namespace py = pybind11;

PYBIND11_MODULE(_ffvo, m) {
  m.doc() = "FFVO: monocular driving video -> camera poses and a 3-D map (docs/python.md)";
  m.attr("__version__") = FFVO_VERSION;
  py::register_exception<ffvo::Error>(m, "Error", PyExc_RuntimeError);

  m.def(
      "read_image",
      [](const py::object& path_arg) {
        const std::string path = ffvo::python::fspath(path_arg);
        ffvo::model::RgbImage img;
        {
          py::gil_scoped_release nogil;
          img = ffvo::model::read_image(path);
        }
        return ffvo::python::take(std::move(img.rgb), {img.height, img.width, 3});
      },
      py::arg("path"),
      "Reads a PNG or JPEG as (H, W, 3) uint8 RGB, decoded exactly as `ffvo run` decodes its input\n"
      "(grey replicated, 16-bit samples keep their high byte, alpha dropped). Raises ffvo.Error naming\n"
      "the file when it is missing or unreadable.");

  ffvo::python::bind_model(m);
  ffvo::python::bind_pipeline(m);
}
