// Replacement of the global operator new for gmnf's executables (linked in as
// the object library gmnf::huge_page_new; not part of the gmnf_core library,
// so programs that embed gmnf keep their own allocator unless they opt in).
//
// Large blocks are placed on 2 MiB boundaries, rounded up to whole 2 MiB
// pages and advised for transparent huge pages before their first touch: a
// fresh 4 KiB page costs one page fault (about 10 us each on the project's
// virtual machine, 2.6 ms per MiB), a huge page one fault per 2 MiB. Small
// blocks go to malloc as usual. Every block comes from malloc or
// posix_memalign, so the standard operator delete (free) releases both.
//
// glibc serves large blocks with mmap and unmaps them on free, but after the
// first such free it raises its mmap threshold and serves later large blocks
// from the heap, where huge pages stay resident after free (the 1.1 M-face
// benchmark's peak RSS went from 600 to 850 MB). A fixed threshold keeps
// every large block in its own mapping.
#include <cstdlib>
#include <new>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "gmnf/core/huge_pages.hpp"

namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kLargeBlock = std::size_t{1} << 20;  // from 1 MiB on

#if defined(__GLIBC__)
[[maybe_unused]] const bool kFixedMmapThreshold = mallopt(M_MMAP_THRESHOLD, static_cast<int>(kLargeBlock)) == 1;
#endif

void* allocate(std::size_t size) {
  if (size >= kLargeBlock && size <= static_cast<std::size_t>(-1) - kHugePage) {
    const std::size_t rounded = (size + kHugePage - 1) / kHugePage * kHugePage;
    void* block = nullptr;
    if (posix_memalign(&block, kHugePage, rounded) == 0) {
      gmnf::advise_huge_pages(block, rounded);
      return block;
    }
  }
  for (;;) {
    if (void* block = std::malloc(size == 0 ? 1 : size)) return block;
    std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}

}  // namespace

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
