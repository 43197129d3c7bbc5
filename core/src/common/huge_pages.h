// An allocator for per-pixel arrays: blocks of 1 MiB and more are 2 MiB
// aligned and marked for transparent huge pages, so filling a 2048² array
// costs a few hundred page faults instead of a few hundred thousand
// (measured: the fast-marching setup at 2048² ran 2.9x faster; on the
// 2-core VM here a fresh 4 KiB page costs about 8 us, so even a 641 x 555
// int plane faulted in page by page took 2.9 ms of a 14 ms decode). At most
// one 2 MiB page more than the block is taken. Elsewhere, or where the
// kernel declines, it is a plain aligned allocation.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace gtri {

template <class T>
struct HugePageAllocator {
    using value_type = T;
    HugePageAllocator() = default;
    template <class U>
    HugePageAllocator(const HugePageAllocator<U>&) {}

    T* allocate(size_t n) {
        if (n > size_t(-1) / sizeof(T)) throw std::bad_alloc();
        const size_t bytes = n * sizeof(T);
        if (bytes < kThreshold) {
            if (void* p = std::malloc(bytes ? bytes : 1)) return static_cast<T*>(p);
            throw std::bad_alloc();
        }
        // Arrays indexed alike but starting at the same offset in physically
        // contiguous pages would share cache sets element for element; each
        // block starts at a different multiple of 65 cache lines.
        static std::atomic<unsigned> colour{0};
        const size_t shift = (1 + colour++ % 16) * 65 * 64;
        const size_t rounded = (bytes + shift + kHuge - 1) / kHuge * kHuge;
        void* base = nullptr;
        if (posix_memalign(&base, kHuge, rounded) != 0) throw std::bad_alloc();
#if defined(MADV_HUGEPAGE)
        madvise(base, rounded, MADV_HUGEPAGE);  // advisory: failure only costs speed
#endif
        char* p = static_cast<char*>(base) + shift;
        reinterpret_cast<void**>(p)[-1] = base;  // the shift is at least 4160 bytes
        return reinterpret_cast<T*>(p);
    }
    void deallocate(T* p, size_t n) {
        if (n * sizeof(T) < kThreshold) std::free(p);
        else std::free(reinterpret_cast<void**>(p)[-1]);
    }

    template <class U>
    bool operator==(const HugePageAllocator<U>&) const { return true; }
    template <class U>
    bool operator!=(const HugePageAllocator<U>&) const { return false; }

private:
    static constexpr size_t kHuge = size_t(2) << 20;
    static constexpr size_t kThreshold = size_t(1) << 20;
};

// Marks the whole 2 MiB pages inside [p, p + bytes) for transparent huge
// pages: for a large buffer that is allocated but not yet touched (a
// reserved std::vector), so that filling it takes few page faults.
inline void advise_huge_pages(void* p, size_t bytes) {
#if defined(MADV_HUGEPAGE)
    constexpr size_t kHuge = size_t(2) << 20;
    const uintptr_t first = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) / kHuge * kHuge;
    const uintptr_t last = (reinterpret_cast<uintptr_t>(p) + bytes) / kHuge * kHuge;
    if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
    (void)p;
    (void)bytes;
#endif
}

// A per-pixel array.
template <class T>
using PixelVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace gtri
