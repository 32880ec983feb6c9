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
// So a released mapping is kept (MappingCache, at most 128) and handed to
// the next large request it fits, best fit, its tail beyond the request kept
// for the next. When no kept block fits, the request is mapped and its front is
// filled with the kept blocks' pages, the largest first (mremap moves them as
// they are; a block larger than what is still needed keeps its tail), and
// only the rest is fresh. Fresh memory is then mapped only once nothing is
// kept, so the resident memory grows only where it would without the cache
// (the kept blocks count where the requester has not written yet). A block
// reserved much larger than it is filled asks for fresh pages
// (FreshPagesScope, gmnf/core/huge_pages.hpp): it skips the kept blocks, and
// they are returned first, for the same reason. Until 2026-12-24 the largest
// kept block grew instead and the others were returned: huge pages faulted
// in (/proc/vmstat thp_fault_alloc) went from 632 to 522 MB for the
// mug-scan pipeline, 694 to 686 MB for a `gmnf denoise` of the 1.1 M-face
// mesh and 426 to 348 MB for `gmnf denoise --auto` of the mug scan's mesh,
// peak RSS 454 -> 458 MB, 574, 282 and (Bunny0.2 `--auto`) 53 MB unchanged.
// Until the eighth session (2026-12-24) a reused block's tail went back to the kernel,
// though the block's next use would take it: keeping it took those three
// from 522 to 436, 686 to 622 and 348 to 310-324 MB of huge pages, at the
// same peak RSS (470, 574-575, 283 and 53-54 MB).
// Between fresh mappings the kept blocks stay resident, so memory that grows
// elsewhere meanwhile (malloc) can take the total above what it would be
// without them.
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
using Kept = gmnf::MappingCache<128>;
Kept& kept() {
  alignas(Kept) static unsigned char storage[sizeof(Kept)];
  static Kept* const cache = new (storage) Kept();
  return *cache;
}

// A kept block of at least `bytes` (a multiple of 2 MiB), its tail kept in
// turn (returned only when the cache is full); nullptr if none fits.
void* reuse_kept(std::size_t bytes) {
  const gmnf::MappedBlock block = kept().take(bytes);
  if (block.address == 0) return nullptr;
  if (block.bytes > bytes && !kept().put({block.address + bytes, block.bytes - bytes}))
    munmap(reinterpret_cast<void*>(block.address + bytes), block.bytes - bytes);
  if (!mappings().insert(block.address, bytes)) {
    munmap(reinterpret_cast<void*>(block.address), bytes);
    return nullptr;
  }
  return reinterpret_cast<void*>(block.address);
}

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

// Moves the pages of [from, from + bytes) to `to`, replacing the fresh pages
// mapped there (both 2 MiB-aligned, bytes a multiple of 2 MiB), 2 MiB at a
// time: a kept block may span several mappings (it was assembled from
// others), which one mremap moves only on kernels from 6.17, and each of its
// huge pages lies in one mapping. Returns `bytes` when all moved, else the
// offset of the 2 MiB whose move failed; the source's pages from there on
// are then unmapped.
std::size_t move_pages(std::uintptr_t from, std::uintptr_t to, std::size_t bytes) {
  for (std::size_t done = 0; done < bytes; done += kHugePage) {
    if (mremap(reinterpret_cast<void*>(from + done), kHugePage, kHugePage, MREMAP_MAYMOVE | MREMAP_FIXED,
               reinterpret_cast<void*>(to + done)) != MAP_FAILED)
      continue;
    munmap(reinterpret_cast<void*>(from + done), bytes - done);
    return done;
  }
  return bytes;
}

// Fills [block, block + bytes) from its start with kept blocks' pages, the
// largest first, until it is covered or nothing is kept; a block larger than
// what is left keeps its tail. Their pages move as they are (no fresh page is
// zeroed for them); the rest of the block stays fresh. False when a move
// failed. A failed move may have unmapped its target first (kernels before
// 6.11 do) and another thread's mmap may have taken that gap at once, so the
// block cannot be handed out: all of it is unmapped then but that 2 MiB (at
// worst 2 MiB of address space stays mapped).
bool fill_from_kept(std::uintptr_t block, std::size_t bytes) {
  for (std::size_t offset = 0; offset < bytes;) {
    const gmnf::MappedBlock b = kept().take_largest();
    if (b.address == 0) return true;
    const std::size_t n = b.bytes < bytes - offset ? b.bytes : bytes - offset;
    if (b.bytes > n && !kept().put({b.address + n, b.bytes - n}))
      munmap(reinterpret_cast<void*>(b.address + n), b.bytes - n);
    const std::size_t moved = move_pages(b.address, block + offset, n);
    if (moved < n) {
      const std::uintptr_t gap = block + offset + moved;
      if (gap > block) munmap(reinterpret_cast<void*>(block), gap - block);
      if (gap + kHugePage < block + bytes)
        munmap(reinterpret_cast<void*>(gap + kHugePage), block + bytes - (gap + kHugePage));
      return false;
    }
    offset += n;
  }
  return true;
}

void* map_huge(std::size_t size) {
  if (size > static_cast<std::size_t>(-1) / 2) return nullptr;
  const std::size_t bytes = (size + kHugePage - 1) / kHugePage * kHugePage;
  const bool fresh_only = gmnf::fresh_pages_requested();
  if (!fresh_only) {
    if (void* reused = reuse_kept(bytes)) return reused;
  } else {
    // Fresh pages while the kept blocks stay would raise the resident memory
    // above what it would be without them (Bunny0.2 `--auto`: 69 MB against 53).
    kept().drain([](const gmnf::MappedBlock& b) { munmap(reinterpret_cast<void*>(b.address), b.bytes); });
  }
  if (mappings().full()) return nullptr;
  const Reservation r = reserve(bytes, PROT_READ | PROT_WRITE, 0);
  if (r.start == 0) return nullptr;
  trim(r, bytes);
  void* const block = reinterpret_cast<void*>(r.aligned);
  gmnf::advise_huge_pages(block, bytes);  // a hint: without it, ordinary pages
  // Nothing kept fits: the block takes what is kept, and only the rest is fresh.
  if (!fresh_only && !fill_from_kept(r.aligned, bytes)) return nullptr;  // unmapped already
  if (!mappings().insert(r.aligned, bytes)) {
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

#ifdef GMNF_HUGE_PAGE_NEW_MMAP
// Tells gmnf::released_blocks_kept() (gmnf::PageWarmer) that released blocks stay resident.
const struct NoteKept {
  NoteKept() { gmnf::detail::note_released_blocks_kept(); }
} note_kept;
#endif

}  // namespace

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void operator delete(void* block) noexcept { release(block); }
void operator delete[](void* block) noexcept { release(block); }
void operator delete(void* block, std::size_t) noexcept { release(block); }
void operator delete[](void* block, std::size_t) noexcept { release(block); }
