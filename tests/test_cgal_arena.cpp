#include <gtest/gtest.h>

#include <cstdint>

#include "common/cgal_arena.h"

using namespace gtri;

TEST(CgalArena, AllocationsComeFromTheLiveArenaAlignedAndApart) {
    CgalArenaAllocator<double> doubles;
    CgalArenaAllocator<char> chars;
    EXPECT_EQ(CgalArena::current(), nullptr);
    double* outside = doubles.allocate(4);  // no arena: std::allocator
    {
        CgalArena arena(1 << 16);
        EXPECT_EQ(CgalArena::current(), &arena);
        EXPECT_FALSE(arena.owns(outside));
        char* c = chars.allocate(3);
        double* d = doubles.allocate(10);
        double* big = doubles.allocate(100000);  // past the first chunk: a chunk of its own
        EXPECT_TRUE(arena.owns(c) && arena.owns(d) && arena.owns(big));
        EXPECT_EQ(reinterpret_cast<uintptr_t>(d) % alignof(double), 0u);
        EXPECT_GE(reinterpret_cast<char*>(d), c + 3);
        for (int i = 0; i < 100000; ++i) big[i] = i;  // writable, and d is untouched
        d[9] = 1.5;
        EXPECT_EQ(big[99999], 99999.0);
        {
            CgalArena inner(1 << 16);
            EXPECT_EQ(CgalArena::current(), &inner);
            EXPECT_FALSE(inner.owns(d));
        }
        EXPECT_EQ(CgalArena::current(), &arena);
        doubles.deallocate(d, 10);  // a no-op: the arena frees it
        doubles.deallocate(outside, 4);  // not the arena's: freed now
        outside = nullptr;
    }
    EXPECT_EQ(CgalArena::current(), nullptr);
}
