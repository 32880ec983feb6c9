// Replacement of the global operator new / delete for gmnf's executables
// (linked in through gmnf_use_huge_page_new; not part of the gmnf_core
// library, so programs that embed gmnf keep their own allocator unless they
// opt in).
//
// Blocks from 1 MiB on get a mapping of their own: 2 MiB-aligned, rounded up
// to whole 2 MiB pages and advised for transparent huge pages before their
// first touch. A fresh 4 KiB page costs one page fault (about 10 us each on the
// project's virtual machine, 2.6 ms per MiB); a huge page one fault per 2 MiB,
// but its 2 MiB are zeroed then, and on that machine first touch ran at 0.5 to
// 2.4 GB/s: on the 1.1 M-face mesh, 17 to 22 % of a `gmnf denoise` (1 thread,
// 5 iterations) went to the kernel zeroing pages, for 1.2 GB mapped against a
// peak of 0.59 GB.
//
// So a released mapping is kept (MappingCache, at most 32) and handed to the
// next large request it fits, best fit, its tail beyond the request returned.
// When no kept block fits, the largest is grown to the request (mremap: its
// pages move as they are, only the extension is fresh) and every other kept
// block is returned. Without the cache the largest block would have been
// unmapped and the whole request mapped fresh, so once the requester has
// written its block the resident memory is no more than it would be then
// (before that, the grown block's resident head counts where fresh pages
// would not). Returning all of them and mapping fresh, as before, left every
// request after one a little larger than any kept block (22 MB against 20)
// without a block: `strace` of a `gmnf denoise --auto` of the mug scan's mesh
// counted 610 MB of fresh mappings before and 541 MB with the growth, for a
// peak RSS of 297 MB. Between fresh mappings the kept blocks
// stay resident, so memory that grows elsewhere meanwhile (malloc, or a
// vector regrowing into a kept block, whose unwritten tail is resident where
// fresh pages would not be) can take the total above that; the peak RSS
// measured on the benchmark's meshes did not change (588 MB on the 1.1 M
// mesh, 50 MB on Bunny0.2, 501 MB on the mug-scan pipeline). A block reserved
// much larger than it is filled asks for fresh pages (FreshPagesScope,
// gmnf/core/huge_pages.hpp), which skips the kept blocks.
// Small blocks, and everything that is not a mapping of ours, go to malloc /
// free as usual; malloc's own policy (its mmap threshold, used by C code and
// Eigen) is left alone.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

#include "gmnf/core/address_table.hpp"
#include "gmnf/core/huge_pages.hpp"
#include "gmnf/core/mapping_cache.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#define GMNF_HUGE_PAGE_NEW_MMAP 1
#endif

namespace {

constexpr std::size_t kHugePage = gmnf::kHugePageBytes;
constexpr std::size_t kLargeBlock = std::size_t{1} << 20;

#ifdef GMNF_HUGE_PAGE_NEW_MMAP
// The live mappings; when the table is full, further large blocks come from malloc.
using Mappings = gmnf::AddressTable<8192>;

// Constructed on first use and never destroyed: blocks may be deleted during
// static destruction, after any ordinary static object would be gone.
Mappings& mappings() {
  alignas(Mappings) static unsigned char storage[sizeof(Mappings)];
  static Mappings* const table = new (storage) Mappings();
  return *table;
}

// Released mappings kept for reuse; constructed like the table.
using Kept = gmnf::MappingCache<32>;
Kept& kept() {
  alignas(Kept) static unsigned char storage[sizeof(Kept)];
  static Kept* const cache = new (storage) Kept();
  return *cache;
}

// A kept block of at least `bytes` (a multiple of 2 MiB), its tail returned; nullptr if none fits.
void* reuse_kept(std::size_t bytes) {
  const gmnf::MappedBlock block = kept().take(bytes);
  if (block.address == 0) return nullptr;
  if (block.bytes > bytes) munmap(reinterpret_cast<void*>(block.address + bytes), block.bytes - bytes);
  if (!mappings().insert(block.address, bytes)) {
    munmap(reinterpret_cast<void*>(block.address), bytes);
    return nullptr;
  }
  return reinterpret_cast<void*>(block.address);
}

void unmap(const gmnf::MappedBlock& b) { munmap(reinterpret_cast<void*>(b.address), b.bytes); }

// `bytes` of address space and one huge page more, and the 2 MiB-aligned
// address within it; {0, 0} when mmap fails.
struct Reservation {
  std::uintptr_t start = 0, aligned = 0;
};
Reservation reserve(std::size_t bytes, int protection, int flags) {
  void* raw = mmap(nullptr, bytes + kHugePage, protection, MAP_PRIVATE | MAP_ANONYMOUS | flags, -1, 0);
  if (raw == MAP_FAILED) return {};
  const std::uintptr_t start = reinterpret_cast<std::uintptr_t>(raw);
  return {start, (start + kHugePage - 1) & ~(std::uintptr_t{kHugePage} - 1)};
}

// Unmaps what the reservation holds outside [aligned, aligned + bytes).
void trim(const Reservation& r, std::size_t bytes) {
  if (r.aligned > r.start) munmap(reinterpret_cast<void*>(r.start), r.aligned - r.start);
  const std::uintptr_t tail = r.aligned + bytes, end = r.start + bytes + kHugePage;
  if (end > tail) munmap(reinterpret_cast<void*>(tail), end - tail);
}

// `block` grown (or, if another thread kept a larger one meanwhile, shrunk)
// to `bytes`: in place when the address space
// after it is free, else moved to a 2 MiB-aligned range. Its pages move with
// it; nullptr (the block unmapped) on failure.
void* grow(const gmnf::MappedBlock& block, std::size_t bytes) {
  void* old = reinterpret_cast<void*>(block.address);
  void* grown = mremap(old, block.bytes, bytes, 0);
  if (grown == MAP_FAILED) {
    const Reservation r = reserve(bytes, PROT_NONE, MAP_NORESERVE);
    if (r.start == 0) {
      unmap(block);
      return nullptr;
    }
    grown = mremap(old, block.bytes, bytes, MREMAP_MAYMOVE | MREMAP_FIXED, reinterpret_cast<void*>(r.aligned));
    // The reservation's head and tail are ours either way. Its middle is the
    // block's now, or, on failure, may already have been unmapped by the
    // kernel and taken by another thread's mapping: it is left as it is (at
    // worst address space without memory stays reserved).
    trim(r, bytes);
    if (grown == MAP_FAILED) {
      unmap(block);  // a failed mremap leaves the old mapping as it was
      return nullptr;
    }
  }
  gmnf::advise_huge_pages(grown, bytes);
  return grown;
}

void* map_huge(std::size_t size) {
  if (size > static_cast<std::size_t>(-1) / 2) return nullptr;
  const std::size_t bytes = (size + kHugePage - 1) / kHugePage * kHugePage;
  void* block = nullptr;
  if (!gmnf::fresh_pages_requested()) {
    if (void* reused = reuse_kept(bytes)) return reused;
    // Nothing kept fits: the largest kept block grows, the others go.
    const gmnf::MappedBlock largest = kept().take_largest();
    kept().drain(unmap);
    if (largest.address != 0) {
      if (mappings().full()) unmap(largest);
      else block = grow(largest, bytes);
    }
  } else {
    kept().drain(unmap);
  }
  // What is kept is returned also when the block then comes from malloc (the table is full).
  if (mappings().full()) {
    if (block) munmap(block, bytes);
    return nullptr;
  }
  if (!block) {
    const Reservation r = reserve(bytes, PROT_READ | PROT_WRITE, 0);
    if (r.start == 0) return nullptr;
    trim(r, bytes);
    block = reinterpret_cast<void*>(r.aligned);
    gmnf::advise_huge_pages(block, bytes);  // a hint: without it, ordinary pages
  }
  if (!mappings().insert(reinterpret_cast<std::uintptr_t>(block), bytes)) {
    munmap(block, bytes);
    return nullptr;
  }
  return block;
}
#endif

void* allocate(std::size_t size) {
#ifdef GMNF_HUGE_PAGE_NEW_MMAP
  if (size >= kLargeBlock)
    if (void* block = map_huge(size)) return block;
#endif
  for (;;) {
    if (void* block = std::malloc(size == 0 ? 1 : size)) return block;
    std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}

void release(void* block) noexcept {
  if (block == nullptr) return;
#ifdef GMNF_HUGE_PAGE_NEW_MMAP
  // Only 2 MiB-aligned addresses can be ours; the table decides.
  if ((reinterpret_cast<std::uintptr_t>(block) & (kHugePage - 1)) == 0)
    if (const std::size_t bytes = mappings().remove(reinterpret_cast<std::uintptr_t>(block))) {
      if (!kept().put({reinterpret_cast<std::uintptr_t>(block), bytes})) munmap(block, bytes);
      return;
    }
#endif
  std::free(block);
}

}  // namespace

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void operator delete(void* block) noexcept { release(block); }
void operator delete[](void* block) noexcept { release(block); }
void operator delete(void* block, std::size_t) noexcept { release(block); }
void operator delete[](void* block, std::size_t) noexcept { release(block); }
