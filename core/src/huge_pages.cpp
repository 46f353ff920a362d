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
