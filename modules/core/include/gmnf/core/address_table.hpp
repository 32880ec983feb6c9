#pragma once
/// A fixed-capacity, thread-safe table from addresses to sizes that never
/// allocates: the bookkeeping of the huge-page operator new
/// (modules/core/src/huge_page_new.cpp), which cannot call operator new itself.
#include <cstddef>
#include <cstdint>
#include <mutex>

namespace gmnf {

/// Open addressing with linear probing over `Slots` entries, removal by
/// backward shift (no tombstones); at most Slots / 2 entries, so that probe
/// runs stay short and always end. Key 0 is reserved (empty slot).
template <std::size_t Slots>
class AddressTable {
  static_assert(Slots >= 2, "AddressTable needs at least two slots");

 public:
  /// Adds `address` -> `size` (size > 0); false when the table is full.
  bool insert(std::uintptr_t address, std::size_t size) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (address == 0 || size == 0 || count_ + 1 > Slots / 2) return false;
    std::size_t slot = home(address);
    while (address_[slot] != 0) slot = (slot + 1) % Slots;
    address_[slot] = address;
    size_[slot] = size;
    ++count_;
    return true;
  }

  /// The size stored for `address`, which is forgotten; 0 if absent.
  std::size_t remove(std::uintptr_t address) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (address == 0) return 0;
    std::size_t slot = home(address);
    while (address_[slot] != address) {
      if (address_[slot] == 0) return 0;
      slot = (slot + 1) % Slots;
    }
    const std::size_t size = size_[slot];
    // Later entries of the probe run move into the hole unless their home
    // lies cyclically in (hole, next], where they are still reachable.
    std::size_t hole = slot;
    for (std::size_t next = (slot + 1) % Slots; address_[next] != 0; next = (next + 1) % Slots) {
      const std::size_t want = home(address_[next]);
      const bool reachable = hole <= next ? (hole < want && want <= next) : (hole < want || want <= next);
      if (!reachable) {
        address_[hole] = address_[next];
        size_[hole] = size_[next];
        hole = next;
      }
    }
    address_[hole] = 0;
    --count_;
    return size;
  }

  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return count_;
  }

  /// True when insert would refuse (checked before the allocator maps memory).
  bool full() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return count_ + 1 > Slots / 2;
  }

  /// The slot probing starts from (a multiplicative hash of the 2 MiB page).
  static std::size_t home(std::uintptr_t address) {
    return static_cast<std::size_t>(((address >> 21) * 0x9E3779B97F4A7C15ull) >> 32) % Slots;
  }

 private:
  mutable std::mutex mutex_;
  std::uintptr_t address_[Slots] = {};
  std::size_t size_[Slots] = {};
  std::size_t count_ = 0;
};

}  // namespace gmnf
