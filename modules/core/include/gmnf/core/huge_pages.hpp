#pragma once
/// Large buffers backed by transparent huge pages where the kernel offers them.
///
/// A fresh buffer costs one page fault per 4 KiB page on first touch; on
/// virtual machines a fault is expensive enough that the filter's setup on a
/// million faces spent a quarter of its time in them. madvise(MADV_HUGEPAGE)
/// before the first touch lets the kernel map 2 MiB pages instead when
/// /sys/kernel/mm/transparent_hugepage/enabled is "madvise" (Debian's setting;
/// with "always" it happens anyway). Elsewhere, or when the kernel declines,
/// this is only a hint and changes nothing.
#include <cstddef>
#include <iterator>
#include <vector>

namespace gmnf {

/// The size of a transparent huge page on x86-64 Linux.
constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;

/// Asks for huge pages on the 2 MiB-aligned part of [data, data + bytes)
/// (no-op for small ranges and on systems without madvise).
void advise_huge_pages(const void* data, std::size_t bytes);

/// While an object of this class lives, the executables' operator new
/// (modules/core/src/huge_page_new.cpp) gives this thread's large blocks
/// fresh pages, never a released block it kept: for buffers reserved larger
/// than they may be filled, whose untouched pages take no memory only while
/// they are fresh. Nests; elsewhere it changes nothing.
class FreshPagesScope {
 public:
  FreshPagesScope();
  ~FreshPagesScope();
  FreshPagesScope(const FreshPagesScope&) = delete;
  FreshPagesScope& operator=(const FreshPagesScope&) = delete;
};

/// True while a FreshPagesScope lives on this thread.
bool fresh_pages_requested();

/// v.reserve(capacity), with the new storage advised for huge pages before
/// anything is written to it. Keeps the contents. Reserves exactly: meant for
/// buffers sized once, not for growing one element at a time.
template <typename T>
void reserve_huge(std::vector<T>& v, std::size_t capacity) {
  if (v.capacity() >= capacity) return;
  std::vector<T> fresh;
  fresh.reserve(capacity);
  advise_huge_pages(fresh.data(), capacity * sizeof(T));
  fresh.insert(fresh.end(), std::make_move_iterator(v.begin()), std::make_move_iterator(v.end()));
  v.swap(fresh);
}

/// v.resize(size) through reserve_huge.
template <typename T>
void resize_huge(std::vector<T>& v, std::size_t size) {
  reserve_huge(v, size);
  v.resize(size);
}

/// v.assign(size, value) through reserve_huge.
template <typename T>
void assign_huge(std::vector<T>& v, std::size_t size, const T& value) {
  v.clear();  // nothing to keep
  reserve_huge(v, size);
  v.assign(size, value);
}

}  // namespace gmnf
