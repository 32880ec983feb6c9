#include "gmnf/core/huge_pages.hpp"

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace gmnf {
namespace {
thread_local int fresh_pages_scopes = 0;
}  // namespace

FreshPagesScope::FreshPagesScope() { ++fresh_pages_scopes; }
FreshPagesScope::~FreshPagesScope() { --fresh_pages_scopes; }
bool fresh_pages_requested() { return fresh_pages_scopes > 0; }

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
