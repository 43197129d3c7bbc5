// Vertex positions: the quadtree occupancy code of versions 1/2 and 3.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "format/position_coder.h"
#include "common/position_grid.h"
#include "format/range_coder.h"

using namespace gtri;

namespace {

std::vector<Point> random_points(int w, int h, int n, bool clustered, unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<Point> pts = {{0, 0}, {w - 1, 0}, {0, h - 1}, {w - 1, h - 1}};
    for (int i = 0; i < n; ++i) {
        int x = int(rng() % unsigned(w)), y = int(rng() % unsigned(h));
        if (clustered) y = std::clamp(int(0.4 * x * h / w) + int(rng() % 5u) - 2, 0, h - 1);  // along a line
        pts.push_back({x, y});
    }
    sort_canonical(pts);
    return pts;
}

// Jittered lattice: what farthest point sampling gives, well spread.
std::vector<Point> spread_points(int w, int h, int step, unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<Point> pts = {{0, 0}, {w - 1, 0}, {0, h - 1}, {w - 1, h - 1}};
    for (int y = step / 2; y < h; y += step)
        for (int x = step / 2; x < w; x += step)
            pts.push_back({std::min(w - 1, x + int(rng() % 5u) - 2), std::min(h - 1, y + int(rng() % 5u) - 2)});
    sort_canonical(pts);
    return pts;
}

std::vector<uint8_t> code(const std::vector<Point>& pts, int w, int h, bool v3, int prior = -1) {
    std::vector<uint8_t> out;
    RangeEncoder rc(out);
    encode_positions(rc, pts, w, h, v3, prior);
    rc.finish();
    return out;
}

}  // namespace

TEST(PositionCoder, RoundTripsInBothVersionsAndEveryPrior) {
    const int sizes[][2] = {{2, 2}, {3, 700}, {700, 3}, {257, 129}, {512, 512}};
    unsigned seed = 1;
    for (const auto& s : sizes) {
        const int w = s[0], h = s[1];
        for (int n : {0, 10, 300}) {
            for (bool clustered : {false, true}) {
                const std::vector<Point> pts = random_points(w, h, n, clustered, seed++);
                for (int prior = -1; prior <= 4; ++prior) {
                    for (bool v3 : {false, true}) {
                        if (!v3 && prior != -1) continue;
                        const std::vector<uint8_t> bytes = code(pts, w, h, v3, prior);
                        RangeDecoder rd(bytes.data(), bytes.size());
                        std::vector<Point> back;
                        ASSERT_TRUE(decode_positions(rd, pts.size(), w, h, v3, back)) << w << "x" << h << " n " << n;
                        EXPECT_EQ(back, pts) << w << "x" << h << " n " << n << " v3 " << v3 << " prior " << prior;
                        EXPECT_FALSE(rd.overrun());
                    }
                }
            }
        }
    }
}

TEST(PositionCoder, VersionThreeIsShorterOnSpreadAndClusteredSets) {
    // The density prior pays on well-spread sets (geodesic samples), the
    // neighbour contexts on clustered ones (error-driven samples); the
    // encoder's choice of prior keeps it from losing on either.
    for (unsigned seed = 1; seed <= 3; ++seed) {
        const std::vector<Point> spread = spread_points(512, 384, 24, seed);
        const std::vector<Point> line = random_points(512, 384, 1500, true, seed);
        for (const auto* pts : {&spread, &line}) {
            const size_t v2 = code(*pts, 512, 384, false).size(), v3 = code(*pts, 512, 384, true).size();
            EXPECT_LT(double(v3), 0.97 * double(v2)) << "seed " << seed << (pts == &spread ? " spread" : " clustered")
                                                      << ": " << v3 << " vs " << v2 << " bytes";
        }
    }
}

TEST(PositionCoder, TruncatedOrWrongCountFails) {
    const std::vector<Point> pts = random_points(300, 200, 400, false, 9);
    const std::vector<uint8_t> bytes = code(pts, 300, 200, true);
    for (size_t keep : {size_t(0), size_t(3), bytes.size() / 2}) {
        RangeDecoder rd(bytes.data(), keep);
        std::vector<Point> back;
        const bool ok = decode_positions(rd, pts.size(), 300, 200, true, back);
        EXPECT_TRUE(!ok || rd.overrun()) << "kept " << keep << " of " << bytes.size();
    }
    RangeDecoder rd(bytes.data(), bytes.size());
    std::vector<Point> back;
    EXPECT_FALSE(decode_positions(rd, pts.size() + 1, 300, 200, true, back));  // one more than coded
}

// Version 7: the vertex lattice (position_grid.h).
TEST(PositionGrid, LatticeHoldsEveryStepAndTheLastRowAndColumn) {
    for (int w : {2, 3, 9, 10, 257}) {
        for (int shift = 0; shift <= kMaxPositionShift; ++shift) {
            const PositionGrid grid(w, 7, shift);
            // Brute force: the lattice columns, and each pixel's nearest.
            std::vector<int> cols;
            for (int x = 0; x < w; ++x)
                if (x % (1 << shift) == 0 || x == w - 1) cols.push_back(x);
            ASSERT_EQ(grid.coarse_w(), int(cols.size())) << w << " shift " << shift;
            for (int c = 0; c < grid.coarse_w(); ++c) {
                const Point fine = grid.to_fine({c, 0});
                EXPECT_EQ(fine[0], cols[size_t(c)]);
                EXPECT_TRUE(grid.holds(fine[0], fine[1]));
                EXPECT_EQ(grid.to_coarse(fine), (Point{c, 0}));
            }
            for (int x = 0; x < w; ++x) {
                const int got = grid.nearest(x) % w;  // (row 0: the pixel index is x)
                int best = cols[0];
                for (int c : cols)
                    if (std::abs(c - x) < std::abs(best - x) || (std::abs(c - x) == std::abs(best - x) && c > best))
                        best = c;
                EXPECT_EQ(got, best) << "w " << w << " shift " << shift << " x " << x;
                EXPECT_EQ(grid.holds(x, 0), std::find(cols.begin(), cols.end(), x) != cols.end());
            }
        }
    }
}

namespace {
std::vector<Point> on_lattice(const std::vector<Point>& pts, int w, int h, int shift) {
    const PositionGrid grid(w, h, shift);
    std::vector<Point> out;
    for (const Point& p : pts) {
        const int32_t q = grid.nearest(p[1] * w + p[0]);
        out.push_back({q % w, q / w});
    }
    sort_canonical(out);
    return out;
}
}  // namespace

TEST(PositionCoder, LatticeRoundTripsAtOddAndEvenSizes) {
    // Odd and even sizes: the clamped last column and row break the coarse
    // tree's Morton order, which the decoder must restore.
    const int sizes[][2] = {{2, 2}, {3, 700}, {700, 3}, {257, 129}, {256, 130}, {513, 512}};
    unsigned seed = 50;
    for (const auto& s : sizes) {
        const int w = s[0], h = s[1];
        for (int shift = 0; shift <= kMaxPositionShift; ++shift) {
            for (bool clustered : {false, true}) {
                const std::vector<Point> pts = on_lattice(random_points(w, h, 300, clustered, seed++), w, h, shift);
                std::vector<uint8_t> bytes;
                RangeEncoder rc(bytes);
                ASSERT_TRUE(encode_positions(rc, pts, w, h, true, -1, shift));
                rc.finish();
                RangeDecoder rd(bytes.data(), bytes.size());
                std::vector<Point> back;
                int read_shift = -1;
                ASSERT_TRUE(decode_positions(rd, pts.size(), w, h, true, back, &read_shift)) << w << "x" << h;
                EXPECT_EQ(read_shift, shift);
                EXPECT_EQ(back, pts) << w << "x" << h << " shift " << shift;
                EXPECT_FALSE(rd.overrun());
            }
        }
    }
}

TEST(PositionCoder, LatticeRefusesPointsOffItAndSkipsTheFinestLevel) {
    std::vector<Point> pts = on_lattice(random_points(301, 200, 800, false, 77), 301, 200, 1);
    std::vector<uint8_t> sink;
    RangeEncoder rc(sink);
    std::vector<Point> off = pts;
    off.push_back({3, 5});
    sort_canonical(off);
    EXPECT_FALSE(encode_positions(rc, off, 301, 200, true, -1, 1));
    // The same points coded on the lattice skip the finest level, whose
    // empty cells the adaptive models would otherwise learn at a price
    // (here 577 against 586 bytes).
    std::vector<uint8_t> coarse, fine;
    RangeEncoder a(coarse), b(fine);
    ASSERT_TRUE(encode_positions(a, pts, 301, 200, true, -1, 1));
    ASSERT_TRUE(encode_positions(b, pts, 301, 200, true, -1, 0));
    a.finish();
    b.finish();
    EXPECT_LT(coarse.size(), fine.size())
        << coarse.size() << " against " << fine.size() << " bytes for " << pts.size() << " points";
}

TEST(PositionCoder, MortonKeyInterleavesTheCoordinateBits) {
    // Against the definition (docs/FORMAT.md): bit b of x at 2b, of y at 2b + 1.
    std::mt19937 rng(5);
    for (int i = 0; i < 2000; ++i) {
        const Point p{int(rng() % 65536u), int(i < 1000 ? rng() % 65536u : rng() & 0x7FFFFFFFu)};
        uint64_t want = 0;
        for (int b = 0; b < 31; ++b) {
            want |= uint64_t((uint32_t(p[0]) >> b) & 1u) << (2 * b);
            want |= uint64_t((uint32_t(p[1]) >> b) & 1u) << (2 * b + 1);
        }
        ASSERT_EQ(morton_key(p), want) << p[0] << "," << p[1];
    }
    std::vector<Point> pts = {{3, 0}, {0, 2}, {1, 1}, {0, 2}};
    sort_canonical(pts);
    EXPECT_EQ(pts, (std::vector<Point>{{1, 1}, {3, 0}, {0, 2}}));  // keys 3, 5, 8; the repeat dropped
}
