#include "gmnf/core/huge_pages.hpp"

#include <atomic>
#include <cstdint>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace gmnf {
namespace {
thread_local int fresh_pages_scopes = 0;
std::atomic<bool> blocks_kept{false};
}  // namespace

FreshPagesScope::FreshPagesScope() { ++fresh_pages_scopes; }
FreshPagesScope::~FreshPagesScope() { --fresh_pages_scopes; }
bool fresh_pages_requested() { return fresh_pages_scopes > 0; }

bool released_blocks_kept() { return blocks_kept.load(std::memory_order_relaxed); }
void detail::note_released_blocks_kept() { blocks_kept.store(true, std::memory_order_relaxed); }

PageWarmer::PageWarmer(std::size_t bytes) {
  if (bytes == 0 || !released_blocks_kept()) return;
  worker_ = std::thread([bytes] {
    // The thread's own requests are never fresh-only (the scope is per thread).
    char* block = nullptr;
    try {
      block = static_cast<char*>(::operator new(bytes));
    } catch (const std::bad_alloc&) {
      return;  // only a head start: the later stages ask for their memory anyway
    }
    for (std::size_t at = 0; at < bytes; at += 4096) *reinterpret_cast<volatile char*>(block + at) = 0;
    ::operator delete(block);
  });
}

PageWarmer::~PageWarmer() {
  if (worker_.joinable()) worker_.join();
}

void advise_huge_pages(const void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHugePage = kHugePageBytes;
  const std::uintptr_t begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (begin + kHugePage - 1) & ~(kHugePage - 1);
  const std::uintptr_t last = (begin + bytes) & ~(kHugePage - 1);
  if (data == nullptr || last <= first) return;
  // Only a hint: an error (e.g. THP compiled out) leaves ordinary pages.
  (void)madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

}  // namespace gmnf
