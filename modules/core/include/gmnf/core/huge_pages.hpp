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
#include <thread>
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

/// True when the executable links the huge-page operator new, which keeps
/// released large blocks resident for the next large request.
bool released_blocks_kept();

namespace detail {
/// Called once by that operator new (modules/core/src/huge_page_new.cpp).
void note_released_blocks_kept();
}  // namespace detail

/// Pages made ready for later stages while the current one leaves a core
/// idle: from construction on, a helper thread allocates one block of `bytes`
/// (rounded to 2 MiB pages), writes to each of its pages and releases it, so
/// that the executables' operator new keeps it, resident, for the large
/// requests that follow; the destructor waits for the thread. Nothing happens
/// for 0 bytes or without that operator new (a released block would go back
/// to the kernel at once), nor when the block cannot be had.
///
/// Why: the first touch of a fresh page (a fault, and the kernel zeroing it)
/// ran at 0.4 to 0.7 GB/s on the project's virtual machine, against 19 GB/s
/// for memory the process touched before (docs/benchmarks.md); the helper
/// pays it on a core that would idle. Memory mapped, touched and unmapped at
/// once gained nothing there: the pages must stay in the process. The scan
/// pipeline's triangulation warms the guided filter's memory this way while
/// PCL's greedy projection runs on one core.
class PageWarmer {
 public:
  explicit PageWarmer(std::size_t bytes);
  ~PageWarmer();
  PageWarmer(const PageWarmer&) = delete;
  PageWarmer& operator=(const PageWarmer&) = delete;

 private:
  std::thread worker_;
};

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
