#pragma once
/// A fixed-capacity, thread-safe set of released memory mappings kept for
/// reuse: the huge-page operator new (modules/core/src/huge_page_new.cpp)
/// hands a released block to the next request it fits instead of mapping
/// fresh pages. Never allocates (operator new cannot call itself).
#include <cstddef>
#include <cstdint>
#include <mutex>

namespace gmnf {

/// A block of address space: where it starts and how many bytes it spans.
struct MappedBlock {
  std::uintptr_t address = 0;
  std::size_t bytes = 0;
};

/// At most `Slots` blocks. take() is best fit: the smallest block of at least
/// the size asked for, the lower address on a tie (so the outcome does not
/// depend on the order blocks were put in).
template <std::size_t Slots>
class MappingCache {
  static_assert(Slots >= 1, "MappingCache needs at least one slot");

 public:
  /// Keeps `block` (address and bytes non-zero); false when the cache is full.
  bool put(MappedBlock block) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (block.address == 0 || block.bytes == 0 || count_ == Slots) return false;
    blocks_[count_++] = block;
    return true;
  }

  /// Removes and returns the best fit for `bytes`; {0, 0} when none is large enough.
  MappedBlock take(std::size_t bytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::size_t best = Slots;
    for (std::size_t k = 0; k < count_; ++k) {
      const MappedBlock& b = blocks_[k];
      if (b.bytes < bytes) continue;
      if (best == Slots || b.bytes < blocks_[best].bytes ||
          (b.bytes == blocks_[best].bytes && b.address < blocks_[best].address))
        best = k;
    }
    if (best == Slots) return {};
    const MappedBlock found = blocks_[best];
    blocks_[best] = blocks_[--count_];
    return found;
  }

  /// Removes and returns the largest block (the lower address on a tie); {0, 0} when empty.
  MappedBlock take_largest() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (count_ == 0) return {};
    std::size_t best = 0;
    for (std::size_t k = 1; k < count_; ++k) {
      const MappedBlock& b = blocks_[k];
      if (b.bytes > blocks_[best].bytes || (b.bytes == blocks_[best].bytes && b.address < blocks_[best].address))
        best = k;
    }
    const MappedBlock found = blocks_[best];
    blocks_[best] = blocks_[--count_];
    return found;
  }

  /// Removes every block, calling release(block) on each (under the lock:
  /// `release` must not call back into the cache).
  template <typename Release>
  void drain(Release release) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t k = 0; k < count_; ++k) release(blocks_[k]);
    count_ = 0;
  }

  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return count_;
  }

  /// The bytes of all blocks kept.
  std::size_t bytes() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::size_t total = 0;
    for (std::size_t k = 0; k < count_; ++k) total += blocks_[k].bytes;
    return total;
  }

 private:
  mutable std::mutex mutex_;
  MappedBlock blocks_[Slots] = {};
  std::size_t count_ = 0;
};

}  // namespace gmnf
