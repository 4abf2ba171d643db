#include "core/FreshMemory.h"

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace clearview {

void adviseHugePages(void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
    if (!data || bytes < 2 * kHuge)
        return;
    // The whole huge pages inside [data, data + bytes), found on the address and taken as an
    // offset from `data` (no integer becomes a pointer).
    const auto begin = reinterpret_cast<std::uintptr_t>(data);
    const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
    const std::uintptr_t last = (begin + bytes) & ~(kHuge - 1);
    if (last > first)
        (void)madvise(static_cast<char*>(data) + (first - begin), last - first,
                      MADV_HUGEPAGE);  // a hint
#else
    (void)data;
    (void)bytes;
#endif
}

}  // namespace clearview
