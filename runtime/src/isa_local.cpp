// The out-of-line half of runtime/kernels/isa_local.h: code that per-ISA files call but must not
// compile themselves (a throw instantiates std::bad_alloc's inline members).
#include "isa_local.h"

#include <new>

namespace ffvo {
namespace isa_local {

void throw_bad_alloc(size_t) { throw std::bad_alloc(); }

}  // namespace isa_local
}  // namespace ffvo
