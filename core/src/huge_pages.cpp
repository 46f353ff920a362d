#include "skinning/huge_pages.h"

#include <cstdint>
#include <cstdlib>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace skinning {

void adviseHugePages(void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (!data || bytes < kHugePageMinimum) return;
  constexpr std::uintptr_t huge = std::uintptr_t{2} << 20;
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(data) + huge - 1) & ~(huge - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(huge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

void* adviseMalloc(std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  // A block of a few MiB (a factor's columns at tens of thousands of unknowns)
  // is mostly not made of whole aligned huge pages: give it its own, rounded up
  // to whole huge pages, so it faults in at a few 2 MiB pages instead of
  // hundreds of 4 KiB ones.
  constexpr std::size_t huge = std::size_t{2} << 20;
  if (bytes >= kHugePageAlignedFrom && bytes < kHugePageMinimum) {
    const std::size_t rounded = (bytes + huge - 1) & ~(huge - 1);
    void* p = nullptr;
    if (posix_memalign(&p, huge, rounded) != 0) return nullptr;
    madvise(p, rounded, MADV_HUGEPAGE);
    return p;
  }
#endif
  void* p = std::malloc(bytes);
  adviseHugePages(p, bytes);
  return p;
}

void* adviseCalloc(std::size_t count, std::size_t size) {
  // Fresh large blocks come zeroed from mmap, untouched: the advice still applies.
  void* p = std::calloc(count, size);
  if (p && size && count <= SIZE_MAX / size) adviseHugePages(p, count * size);
  return p;
}

}  // namespace skinning
