// A fixed-size array whose every element starts as all-zero bytes, taken
// from calloc, or (from 512 KiB, on Linux) from a mapping of its own marked
// for huge pages: either way fresh pages that the kernel maps only when
// first touched, so a model table of which a small image uses a few entries
// costs those entries, not the table (a palette decode of a 400² drawing
// spent 40 % of its time initialising its 2^18-entry tables). T must be
// trivially copyable, with all-zero bytes its initial state.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace gtri {

template <class T>
class ZeroedArray {
    static_assert(std::is_trivially_copyable<T>::value, "ZeroedArray holds trivially copyable elements");

public:
    ZeroedArray() = default;
    explicit ZeroedArray(size_t n) { reset(n); }
    ZeroedArray(const ZeroedArray& o) { *this = o; }
    ZeroedArray(ZeroedArray&& o) noexcept
        : data_(o.data_), size_(o.size_), map_(o.map_), map_length_(o.map_length_) {
        o.data_ = nullptr, o.size_ = 0, o.map_ = nullptr, o.map_length_ = 0;
    }
    ZeroedArray& operator=(const ZeroedArray& o) {
        if (this == &o) return *this;
        reset(o.size_);
        if (size_) std::memcpy(static_cast<void*>(data_), o.data_, size_ * sizeof(T));
        return *this;
    }
    ZeroedArray& operator=(ZeroedArray&& o) noexcept {
        std::swap(data_, o.data_);
        std::swap(size_, o.size_);
        std::swap(map_, o.map_);
        std::swap(map_length_, o.map_length_);
        return *this;
    }
    ~ZeroedArray() { release(); }

    // n elements, every one zero.
    void reset(size_t n) {
        release();
        if (n == 0) return;
        if (n > size_t(-1) / sizeof(T)) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
        // A table of 512 KiB and more in its own 2 MiB-aligned mapping,
        // marked for huge pages: a table touched all over (a hashed
        // context's) costs a huge page's fault instead of one for each
        // 4 KiB page (about 8 us each on the VM measured: a 1 MiB table
        // touched throughout was a third of a 400² palette decode).
        const size_t bytes = n * sizeof(T);
        if (bytes >= kHugeTable) {
            const size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
            const size_t length = rounded + kHuge;
            void* base = mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
            if (base == MAP_FAILED) throw std::bad_alloc();
            char* aligned = reinterpret_cast<char*>((reinterpret_cast<uintptr_t>(base) + kHuge - 1) / kHuge * kHuge);
            madvise(aligned, rounded, MADV_HUGEPAGE);  // advisory: failure only costs speed
            map_ = base;
            map_length_ = length;
            data_ = reinterpret_cast<T*>(aligned);
            size_ = n;
            return;
        }
#endif
        data_ = static_cast<T*>(std::calloc(n, sizeof(T)));
        if (!data_) throw std::bad_alloc();
        size_ = n;
    }
    size_t size() const { return size_; }
    T& operator[](size_t i) { return data_[i]; }
    const T& operator[](size_t i) const { return data_[i]; }

private:
    void release() {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
        if (map_) {
            munmap(map_, map_length_);
            map_ = nullptr;
            data_ = nullptr;
            size_ = 0;
            return;
        }
#endif
        std::free(data_);
        data_ = nullptr;
        size_ = 0;
    }
    static constexpr size_t kHuge = size_t(2) << 20, kHugeTable = size_t(512) << 10;
    T* data_ = nullptr;
    size_t size_ = 0;
    void* map_ = nullptr;  // the mapping data_ lies in, if any
    size_t map_length_ = 0;
};

}  // namespace gtri
