// An arena for CGAL's triangulation. CGAL allocates faces and vertices in
// blocks of at most a few hundred KiB, each of them fresh memory whose every
// 4 KiB page is a fault when first touched; on this kind of VM a fault costs
// ~15 µs, and at 4096² those faults were about a sixth of the decode. While a
// CgalArena is alive on a thread, CGAL's allocations on that thread are cut
// from its chunks instead (2 MiB aligned and advised for transparent huge
// pages, HugePageAllocator), all released when the arena goes. CGAL frees its
// blocks only with the triangulation, which must therefore end inside the
// arena's lifetime (delaunay.cpp keeps both in one function).
//
// delaunay.cpp (and constrained_delaunay.cpp, alike) makes this CGAL's allocator (CGAL_ALLOCATOR, CGAL's own
// customisation point) before it includes any CGAL header; they are the only
// files of the project that include CGAL.
#pragma once
#include <algorithm>
#include <cstddef>
#include <memory>
#include <new>
#include <vector>

#include "common/huge_pages.h"

namespace gtri {

class CgalArena {
public:
    // chunk_bytes: the first chunk's size (what the triangulation is
    // expected to need); later chunks are as large again.
    explicit CgalArena(size_t chunk_bytes) : chunk_bytes_(std::max(chunk_bytes, size_t(1) << 16)), prev_(current()) {
        current() = this;
    }
    ~CgalArena() {
        current() = prev_;
        for (const Chunk& c : chunks_) HugePageAllocator<char>().deallocate(c.base, c.size);
    }
    CgalArena(const CgalArena&) = delete;
    CgalArena& operator=(const CgalArena&) = delete;

    // The arena alive on this thread, if any.
    static CgalArena*& current() {
        thread_local CgalArena* arena = nullptr;
        return arena;
    }

    void* allocate(size_t bytes, size_t align) {
        if (chunks_.empty() || !fits(chunks_.back(), bytes, align)) {
            const size_t size = std::max(chunk_bytes_, bytes + align);
            chunks_.push_back({HugePageAllocator<char>().allocate(size), size, 0});
        }
        Chunk& c = chunks_.back();
        const size_t at = aligned(c, align);
        c.used = at + bytes;
        return c.base + at;
    }
    bool owns(const void* p) const {
        const char* q = static_cast<const char*>(p);
        for (const Chunk& c : chunks_)
            if (q >= c.base && q < c.base + c.size) return true;
        return false;
    }

private:
    struct Chunk {
        char* base;
        size_t size, used;
    };
    static size_t aligned(const Chunk& c, size_t align) {
        const uintptr_t p = reinterpret_cast<uintptr_t>(c.base) + c.used;
        return c.used + (align - p % align) % align;
    }
    static bool fits(const Chunk& c, size_t bytes, size_t align) { return aligned(c, align) + bytes <= c.size; }

    size_t chunk_bytes_;
    CgalArena* prev_;
    std::vector<Chunk> chunks_;
};

// CGAL's allocator: the thread's arena when there is one, else std::allocator.
template <class T>
struct CgalArenaAllocator {
    using value_type = T;
    CgalArenaAllocator() = default;
    template <class U>
    CgalArenaAllocator(const CgalArenaAllocator<U>&) {}

    T* allocate(size_t n) {
        if (n > size_t(-1) / sizeof(T)) throw std::bad_alloc();
        if (CgalArena* a = CgalArena::current()) return static_cast<T*>(a->allocate(n * sizeof(T), alignof(T)));
        return std::allocator<T>().allocate(n);
    }
    void deallocate(T* p, size_t n) {
        const CgalArena* a = CgalArena::current();
        if (a && a->owns(p)) return;  // goes with the arena
        std::allocator<T>().deallocate(p, n);
    }
    template <class U>
    bool operator==(const CgalArenaAllocator<U>&) const { return true; }
    template <class U>
    bool operator!=(const CgalArenaAllocator<U>&) const { return false; }
};

}  // namespace gtri
