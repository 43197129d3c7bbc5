// A fixed-size array whose every element starts as all-zero bytes, taken
// from calloc: a large block comes as fresh pages the kernel maps only when
// first touched, so a model table of which a small image uses a few entries
// costs those entries, not the table (a palette decode of a 400² drawing
// spent 40 % of its time initialising its 2^18-entry tables). T must be
// trivially copyable, with all-zero bytes its initial state.
#pragma once
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <new>
#include <type_traits>

namespace gtri {

template <class T>
class ZeroedArray {
    static_assert(std::is_trivially_copyable<T>::value, "ZeroedArray holds trivially copyable elements");

public:
    ZeroedArray() = default;
    explicit ZeroedArray(size_t n) { reset(n); }
    ZeroedArray(const ZeroedArray& o) { *this = o; }
    ZeroedArray(ZeroedArray&& o) noexcept : data_(o.data_), size_(o.size_) { o.data_ = nullptr, o.size_ = 0; }
    ZeroedArray& operator=(const ZeroedArray& o) {
        if (this == &o) return *this;
        reset(o.size_);
        if (size_) std::memcpy(static_cast<void*>(data_), o.data_, size_ * sizeof(T));
        return *this;
    }
    ZeroedArray& operator=(ZeroedArray&& o) noexcept {
        std::swap(data_, o.data_);
        std::swap(size_, o.size_);
        return *this;
    }
    ~ZeroedArray() { std::free(data_); }

    // n elements, every one zero.
    void reset(size_t n) {
        std::free(data_);
        data_ = nullptr;
        size_ = 0;
        if (n == 0) return;
        data_ = static_cast<T*>(std::calloc(n, sizeof(T)));
        if (!data_) throw std::bad_alloc();
        size_ = n;
    }
    size_t size() const { return size_; }
    T& operator[](size_t i) { return data_[i]; }
    const T& operator[](size_t i) const { return data_[i]; }

private:
    T* data_ = nullptr;
    size_t size_ = 0;
};

}  // namespace gtri
