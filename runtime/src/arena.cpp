#include "ffvo/runtime/arena.h"

#include <cstdlib>
#include <string>

#include "ffvo/runtime/error.h"

namespace ffvo {

namespace {
size_t round_up(size_t x, size_t a) { return (x + a - 1) / a * a; }
constexpr size_t kMinBlock = size_t(1) << 20;
}  // namespace

Arena::Arena(size_t initial_bytes) {
  if (initial_bytes) add_block(initial_bytes);
}

Arena::~Arena() { release(); }

void Arena::release() {
  for (Block& b : blocks_) std::free(b.data);
  blocks_.clear();
  cur_ = off_ = 0;
}

void Arena::add_block(size_t min_bytes) {
  size_t size = round_up(min_bytes < kMinBlock ? kMinBlock : min_bytes, kAlign);
  void* p = std::aligned_alloc(kAlign, size);
  if (!p) throw Error("arena: cannot allocate " + std::to_string(size) + " bytes");
  blocks_.push_back({static_cast<uint8_t*>(p), size});
}

void* Arena::alloc(size_t bytes) {
  bytes = round_up(bytes ? bytes : 1, kAlign);
  // Walk forward through the blocks already held before adding a new one, so that after
  // reset() a repeated pass reuses the same blocks in the same order.
  while (cur_ < blocks_.size() && off_ + bytes > blocks_[cur_].size) {
    ++cur_;
    off_ = 0;
  }
  if (cur_ == blocks_.size()) {
    add_block(bytes);
    off_ = 0;
  }
  void* p = blocks_[cur_].data + off_;
  off_ += bytes;
  size_t u = used();
  if (u > high_water_) high_water_ = u;
  return p;
}

void Arena::reset(Mark m) {
  if (m.block > cur_ || (m.block == cur_ && m.offset > off_))
    throw Error("arena: reset to a mark that lies after the current position");
  cur_ = m.block;
  off_ = m.offset;
}

void Arena::consolidate() {
  if (blocks_.size() <= 1 || cur_ != 0 || off_ != 0) return;
  // Worst case the high-water mark was reached with the tail of each block unused, so the
  // sum of the block sizes is a safe single size.
  size_t total = capacity();
  release();
  add_block(total);
}

size_t Arena::used() const {
  size_t u = 0;
  for (size_t i = 0; i < cur_ && i < blocks_.size(); ++i) u += blocks_[i].size;
  return u + off_;
}

size_t Arena::capacity() const {
  size_t c = 0;
  for (const Block& b : blocks_) c += b.size;
  return c;
}

}  // namespace ffvo
