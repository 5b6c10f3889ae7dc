// SPDX-License-Identifier: MIT
// Large buffers backed by 2 MiB pages where Linux allows it (transparent huge pages in madvise
// mode). First touch of 4 KiB pages measured 0.2-0.35 GB/s on the project's VM (a page fault is
// ~15 us there), 11 GB/s with huge pages: for a bake's 10-100 MB of arrays, the difference is
// 30-300 ms. Elsewhere it is a hint that costs one system call. Public so that the cache's
// loads (a compact step is one 4-30 MB read) take the same path.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace plume::kernels::detail {

/// Hints that [p, p + bytes) be backed by huge pages (only the 2 MiB-aligned part inside it).
inline void adviseHugePages(void* p, std::size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
    const std::uintptr_t a = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
    const std::uintptr_t b = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
    if (b > a) madvise(reinterpret_cast<void*>(a), b - a, MADV_HUGEPAGE);
#else
    (void)p, (void)bytes;
#endif
}

/// v.resize(n) for a vector (or string) still empty, its storage first advised huge when it is
/// large.
template <class Container>
void resizeHuge(Container& v, std::size_t n) {
    constexpr std::size_t kSize = sizeof(typename Container::value_type);
    if (n * kSize >= (std::size_t(4) << 20) && v.capacity() < n) {
        v.reserve(n);
        adviseHugePages(v.data(), n * kSize);
    }
    v.resize(n);
}

/// An uninitialised array of trivial T on 2 MiB-aligned storage advised huge: for scratch and
/// internal arrays that are written before they are read (no zero fill, no 4 KiB faults).
template <class T>
class HugeArray {
    static_assert(std::is_trivial_v<T>);

  public:
    HugeArray() = default;
    explicit HugeArray(std::size_t n) { reset(n); }
    void reset(std::size_t n) {
        constexpr std::size_t kHuge = std::size_t(2) << 20;
        const std::size_t bytes = (n * sizeof(T) + kHuge - 1) / kHuge * kHuge;
        void* p = bytes ? std::aligned_alloc(kHuge, bytes) : nullptr;
        if (bytes && !p) throw std::bad_alloc();
        adviseHugePages(p, bytes);
        mData.reset(static_cast<T*>(p));
        mSize = n;
    }
    T* data() noexcept { return mData.get(); }
    const T* data() const noexcept { return mData.get(); }
    T& operator[](std::size_t i) noexcept { return mData.get()[i]; }
    const T& operator[](std::size_t i) const noexcept { return mData.get()[i]; }
    std::size_t size() const noexcept { return mSize; }

  private:
    struct Free {
        void operator()(T* p) const noexcept { std::free(p); }
    };
    std::unique_ptr<T, Free> mData;
    std::size_t mSize = 0;
};

}  // namespace plume::kernels::detail
