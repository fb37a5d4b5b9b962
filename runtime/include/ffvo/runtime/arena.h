// A bump arena for the scratch tensors of one forward pass: 64-byte aligned allocations from
// large blocks, mark()/reset(mark) to free everything allocated after a mark. After a warm-up
// pass at a given shape, reserve() has made one block big enough, so later passes allocate
// nothing (blocks are only freed by the destructor or release()).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ffvo {

class Arena {
 public:
  static constexpr size_t kAlign = 64;

  explicit Arena(size_t initial_bytes = 0);
  ~Arena();
  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;

  // 64-byte aligned, uninitialised. Throws ffvo::Error when memory cannot be had.
  void* alloc(size_t bytes);
  template <class T> T* alloc_n(size_t count) { return static_cast<T*>(alloc(count * sizeof(T))); }

  // A position to return to: everything allocated after mark() is freed by reset(mark).
  struct Mark { size_t block = 0, offset = 0; };
  Mark mark() const { return {cur_, off_}; }
  void reset(Mark m);
  void reset() { reset(Mark{}); }

  // After a pass that spilled into several blocks, merges them into one block of the
  // high-water size, so the next pass allocates nothing. Call only with nothing live
  // (after reset()).
  void consolidate();
  void release();  // frees every block

  size_t used() const;            // bytes live now (alignment padding included)
  size_t high_water() const { return high_water_; }
  size_t capacity() const;        // bytes held in blocks
  size_t block_count() const { return blocks_.size(); }

 private:
  struct Block { uint8_t* data; size_t size; };
  std::vector<Block> blocks_;
  size_t cur_ = 0, off_ = 0;  // current block, offset in it
  size_t high_water_ = 0;
  void add_block(size_t min_bytes);
};

}  // namespace ffvo
