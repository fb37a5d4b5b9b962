#include "ffvo/postopt/chunk_schedule.h"

#include <string>

#include "ffvo/runtime/error.h"

namespace ffvo::postopt {

std::vector<FrameRange> chunk_ranges(int64_t n, int size, int overlap) {
  if (n <= 0) throw Error("chunk schedule: no frames");
  if (size <= 1 || overlap <= 0 || 2 * overlap > size)
    throw Error("chunk schedule: chunk size " + std::to_string(size) + " / overlap " + std::to_string(overlap) +
                " invalid (need 0 < overlap <= size / 2)");
  if (n <= size) return {{0, n}};
  const int64_t step = size - overlap;
  const int64_t count = (n - overlap + step - 1) / step;
  std::vector<FrameRange> r;
  for (int64_t i = 0; i < count; ++i) r.push_back({i * step, std::min(i * step + size, n)});
  return r;
}

}  // namespace ffvo::postopt
