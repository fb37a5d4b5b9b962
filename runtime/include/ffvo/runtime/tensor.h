// Non-owning tensor views. Shapes are outermost-first (PyTorch order); strides are in elements.
#pragma once
#include <cstddef>
#include <cstdint>

namespace ffvo {

enum class DType : uint8_t { F32 = 0, F16 = 1, BF16 = 2, S8 = 3, U8 = 4, S32 = 5 };

inline size_t dtype_size(DType t) {
  switch (t) {
    case DType::F32: case DType::S32: return 4;
    case DType::F16: case DType::BF16: return 2;
    case DType::S8: case DType::U8: return 1;
  }
  return 0;
}
const char* dtype_name(DType t);

constexpr int kMaxDims = 4;

struct TensorView {
  void* data = nullptr;
  DType dtype = DType::F32;
  int ndim = 0;
  int64_t shape[kMaxDims] = {0, 0, 0, 0};
  int64_t stride[kMaxDims] = {0, 0, 0, 0};  // elements

  int64_t numel() const {
    int64_t n = 1;
    for (int i = 0; i < ndim; ++i) n *= shape[i];
    return n;
  }
  bool contiguous() const {
    int64_t s = 1;
    for (int i = ndim - 1; i >= 0; --i) {
      if (shape[i] != 1 && stride[i] != s) return false;
      s *= shape[i];
    }
    return true;
  }
  template <class T> T* ptr() const { return static_cast<T*>(data); }

  // Contiguous view of `data` with the given shape.
  static TensorView make(void* data, DType dt, int ndim, const int64_t* shape) {
    TensorView v;
    v.data = data; v.dtype = dt; v.ndim = ndim;
    int64_t s = 1;
    for (int i = ndim - 1; i >= 0; --i) { v.shape[i] = shape[i]; v.stride[i] = s; s *= shape[i]; }
    return v;
  }
};

}  // namespace ffvo
