// SPDX-License-Identifier: MIT
#include "plume/cache/Allocator.h"

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace plume::cache {

bool tuneAllocatorForStreaming() noexcept {
    if (const char* off = std::getenv("PLUME_MALLOC_DEFAULT"); off && std::strcmp(off, "1") == 0)
        return false;
#if defined(__GLIBC__)
    // 32 MiB is the largest threshold mallopt accepts on 64-bit (DEFAULT_MMAP_THRESHOLD_MAX);
    // larger blocks (huge steps) still come from mmap. Setting it also stops glibc's dynamic
    // threshold from moving.
    const bool mmap = mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1;
    const bool trim = mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;  // int: 1 GiB of free heap top kept
    return mmap && trim;
#else
    return false;
#endif
}

}  // namespace plume::cache
