#include "arrays.h"

#include <algorithm>
#include <climits>

namespace ffvo::python {
namespace {

std::string shape_str(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string strides_str(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.strides(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

py::array as_uint8_array(const py::handle& obj, const std::string& what) {
  if (!py::isinstance<py::array>(obj))
    throw py::type_error(what + ": expected a numpy.ndarray of uint8, got " +
                         std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  py::array a = py::reinterpret_borrow<py::array>(obj);
  if (a.dtype().kind() != 'u' || a.dtype().itemsize() != 1)
    throw py::type_error(what + ": dtype " + std::string(py::str(a.dtype())) +
                         ", expected uint8 (8-bit pixels; convert with .astype(numpy.uint8))");
  return a;
}

int to_int(py::ssize_t n, const std::string& what, const char* axis) {
  if (n <= 0 || n > INT_MAX) throw py::value_error(what + ": " + axis + " " + std::to_string(n) + " is out of range");
  return int(n);
}

// Axes [first, first+2) are rows and columns, then channels (if `channel_axis`).
void describe(const py::array& a, int row_axis, bool channel_axis, const std::string& what, ImageArray* out) {
  out->data = static_cast<const uint8_t*>(a.data());
  out->height = to_int(a.shape(row_axis), what, "height");
  out->width = to_int(a.shape(row_axis + 1), what, "width");
  out->channels = channel_axis ? int(a.shape(row_axis + 2)) : 1;
  // numpy may give an axis of length 1 any stride (it is never stepped): such axes count as packed.
  const size_t row_bytes = size_t(out->width) * size_t(out->channels);
  const py::ssize_t channel = channel_axis && out->channels > 1 ? a.strides(row_axis + 2) : 1;
  const py::ssize_t pixel = out->width > 1 ? a.strides(row_axis + 1) : out->channels;
  const py::ssize_t row = out->height > 1 ? a.strides(row_axis) : py::ssize_t(row_bytes);
  // Columns must be packed: FrameView has a row stride only. A column-strided view (a[:, ::2])
  // or a reversed channel order (a[..., ::-1]) would need a hidden copy; the caller makes it.
  if (channel != 1 || pixel != out->channels)
    throw py::value_error(what + ": pixels are not contiguous (shape " + shape_str(a) + ", strides " +
                          strides_str(a) + " bytes); pass numpy.ascontiguousarray(...)");
  if (row < 0 || size_t(row) < row_bytes)
    throw py::value_error(what + ": row stride " + std::to_string(row) + " bytes is negative or shorter than a row (" +
                          std::to_string(row_bytes) + " bytes; strides " + strides_str(a) +
                          "); pass numpy.ascontiguousarray(...)");
  out->row_stride = size_t(row);
}

}  // namespace

ImageArray check_frame(const py::handle& obj, const std::string& what) {
  py::array a = as_uint8_array(obj, what);
  const bool has_channels = a.ndim() == 3;
  if (!(a.ndim() == 2 || (has_channels && (a.shape(2) == 3 || a.shape(2) == 1))))
    throw py::value_error(what + ": shape " + shape_str(a) + ", expected (H, W, 3) RGB or (H, W) grey");
  ImageArray r;
  describe(a, 0, has_channels, what, &r);
  return r;
}

ImageArray check_frames(const py::handle& obj, const std::string& what) {
  py::array a = as_uint8_array(obj, what);
  if (a.ndim() != 4 || a.shape(3) != 3)
    throw py::value_error(what + ": shape " + shape_str(a) + ", expected (T, H, W, 3) RGB frames");
  if (a.shape(0) < 1) throw py::value_error(what + ": no frames (shape " + shape_str(a) + ")");
  ImageArray r;
  describe(a, 1, true, what, &r);
  r.frames = a.shape(0);
  if (r.frames > 1 && a.strides(0) < 0)
    throw py::value_error(what + ": negative frame stride (strides " + strides_str(a) +
                          "); pass numpy.ascontiguousarray(...)");
  r.frame_stride = r.frames > 1 ? size_t(a.strides(0)) : 0;
  return r;
}

model::RgbImage copy_frame(const ImageArray& a, int64_t f) {
  model::RgbImage img;
  img.width = a.width;
  img.height = a.height;
  img.rgb.resize(size_t(a.width) * size_t(a.height) * 3);
  const uint8_t* base = a.data + size_t(f) * a.frame_stride;
  for (int y = 0; y < a.height; ++y) {
    const uint8_t* src = base + size_t(y) * a.row_stride;
    uint8_t* dst = img.rgb.data() + size_t(y) * size_t(a.width) * 3;
    if (a.channels == 3) {
      std::copy(src, src + size_t(a.width) * 3, dst);
    } else {
      for (int x = 0; x < a.width; ++x) dst[3 * x] = dst[3 * x + 1] = dst[3 * x + 2] = src[x];
    }
  }
  return img;
}

py::array_t<double> poses_array(const std::vector<Eigen::Isometry3d>& poses) {
  py::array_t<double> out({py::ssize_t(poses.size()), py::ssize_t(4), py::ssize_t(4)});
  auto w = out.mutable_unchecked<3>();
  for (size_t n = 0; n < poses.size(); ++n) {
    const Eigen::Matrix4d m = poses[n].matrix();
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 4; ++k) w(py::ssize_t(n), i, k) = m(i, k);
  }
  return out;
}

py::array_t<double> poses_array(const std::vector<model::Pose>& poses) {
  py::array_t<double> out({py::ssize_t(poses.size()), py::ssize_t(4), py::ssize_t(4)});
  auto w = out.mutable_unchecked<3>();
  for (size_t n = 0; n < poses.size(); ++n)
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 4; ++k) w(py::ssize_t(n), i, k) = double(poses[n][size_t(i * 4 + k)]);
  return out;
}

py::array_t<double> matrix_array(const Eigen::Matrix3d& m) {
  py::array_t<double> out({py::ssize_t(3), py::ssize_t(3)});
  auto w = out.mutable_unchecked<2>();
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) w(i, k) = m(i, k);
  return out;
}

py::array_t<double> vector_array(const Eigen::Vector3d& v) {
  py::array_t<double> out(py::ssize_t(3));
  auto w = out.mutable_unchecked<1>();
  for (int i = 0; i < 3; ++i) w(i) = v(i);
  return out;
}

}  // namespace ffvo::python
