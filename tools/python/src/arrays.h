// numpy <-> C++ for the bindings: input images checked and described without copying (dtype,
// shape, strides, each refused with a message naming the argument), outputs handed to numpy
// without copying the network's buffers (the array owns the std::vector through a capsule).
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "ffvo/model/image_io.h"
#include "ffvo/model/rotation.h"

namespace ffvo::python {

namespace py = pybind11;

// An 8-bit image (or a stack of them) inside a numpy array: pixels and channels contiguous,
// rows (and frames) at any non-negative stride of at least a row (a frame).
struct ImageArray {
  const uint8_t* data = nullptr;
  int64_t frames = 1;
  int height = 0, width = 0, channels = 3;
  size_t row_stride = 0, frame_stride = 0;  // bytes
};

// A single frame: (H, W, 3) RGB, or (H, W) / (H, W, 1) grey. Raises TypeError (not an array,
// not uint8) or ValueError (shape, strides), naming `what`.
ImageArray check_frame(const py::handle& obj, const std::string& what);
// A stack of RGB frames: (T, H, W, 3), T >= 1.
ImageArray check_frames(const py::handle& obj, const std::string& what);

// Copies frame f of `a` into a packed RGB image (grey replicated). No Python calls: safe
// without the GIL while the array is alive.
model::RgbImage copy_frame(const ImageArray& a, int64_t f);

// A numpy array that owns `v` (moved, not copied) with the given C-order shape. Elem may be a
// packed aggregate of Scalars (Eigen::Vector3f as three floats); the shape must cover it.
template <typename Scalar, typename Elem>
py::array_t<Scalar> take_as(std::vector<Elem>&& v, const std::vector<py::ssize_t>& shape) {
  static_assert(sizeof(Elem) % sizeof(Scalar) == 0, "Elem must be whole Scalars");
  auto* owned = new std::vector<Elem>(std::move(v));
  py::capsule free_it(owned, [](void* p) { delete static_cast<std::vector<Elem>*>(p); });  // owns it from here
  return py::array_t<Scalar>(shape, reinterpret_cast<const Scalar*>(owned->data()), free_it);
}
template <typename T>
py::array_t<T> take(std::vector<T>&& v, const std::vector<py::ssize_t>& shape) {
  return take_as<T>(std::move(v), shape);
}

// (N, 4, 4) float64, row-major matrices.
py::array_t<double> poses_array(const std::vector<Eigen::Isometry3d>& poses);
py::array_t<double> poses_array(const std::vector<model::Pose>& poses);
py::array_t<double> matrix_array(const Eigen::Matrix3d& m);  // (3, 3)
py::array_t<double> vector_array(const Eigen::Vector3d& v);  // (3,)

}  // namespace ffvo::python
