#pragma once
/// Software prefetch for gathers through index lists (a vertex's faces, a
/// face's neighbourhood): the hardware prefetchers follow strides, not
/// indices, so a loop over list entries asks for the record of the entry
/// `kGatherPrefetchDistance` ahead. Prefetching changes no result.
#include <cstddef>

namespace gmnf {

/// How many list entries ahead a gather loop prefetches. Measured on the
/// vertex update of a 1.1M-face mesh (2 threads): 12 entries 53-57 ms per
/// iteration, 48: 48-51, 96-400: 43-47, none: 60-62 (docs/benchmarks.md).
constexpr std::ptrdiff_t kGatherPrefetchDistance = 128;

/// Asks for the cache line that holds the start of *record and, for records
/// longer than a line, the lines after it up to the record's end.
template <class T>
inline void prefetch_record(const T* record) {
  const char* bytes = reinterpret_cast<const char*>(record);
  __builtin_prefetch(bytes);
  if constexpr (sizeof(T) > 64) {
    for (std::size_t offset = 64; offset < sizeof(T); offset += 64) __builtin_prefetch(bytes + offset);
    __builtin_prefetch(bytes + sizeof(T) - 1);
  }
}

/// Prefetches records[list[k + distance]] while a loop reads list entry k of
/// a flat index array ending at `end`.
template <class T>
inline void prefetch_ahead(const T* records, const int* entry, const int* end) {
  if (end - entry > kGatherPrefetchDistance) prefetch_record(records + entry[kGatherPrefetchDistance]);
}

}  // namespace gmnf
