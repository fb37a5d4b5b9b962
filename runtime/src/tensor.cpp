#include "ffvo/runtime/tensor.h"

namespace ffvo {

const char* dtype_name(DType t) {
  switch (t) {
    case DType::F32: return "f32";
    case DType::F16: return "f16";
    case DType::BF16: return "bf16";
    case DType::S8: return "s8";
    case DType::U8: return "u8";
    case DType::S32: return "s32";
  }
  return "?";
}

}  // namespace ffvo
