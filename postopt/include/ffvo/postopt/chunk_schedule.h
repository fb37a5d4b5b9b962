// Which frames form which chunk: windows of `size` frames, consecutive windows sharing `overlap`
// frames (step = size - overlap, ceil((n - overlap) / step) windows, the last one shorter), as
// VGGT-Long / DA3-Streaming. Defaults 120 / 60 (DA3-Streaming). overlap <= size / 2 keeps any
// frame in at most two chunks, which the streaming back end relies on.
#pragma once
#include <cstdint>
#include <vector>

namespace ffvo::postopt {

struct FrameRange {
  int64_t begin = 0, end = 0;  // [begin, end)
};

// Throws ffvo::Error unless n > 0, size > 0 and 0 < overlap <= size / 2.
std::vector<FrameRange> chunk_ranges(int64_t n_frames, int size = 120, int overlap = 60);

}  // namespace ffvo::postopt
