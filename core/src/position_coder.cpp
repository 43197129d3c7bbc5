#include "position_coder.h"

#include <algorithm>
#include <memory>

namespace gtri {

uint64_t morton_key(const Point& p) {
    uint64_t k = 0;
    for (int b = 0; b < 31; ++b) {
        k |= uint64_t((uint32_t(p[0]) >> b) & 1u) << (2 * b);
        k |= uint64_t((uint32_t(p[1]) >> b) & 1u) << (2 * b + 1);
    }
    return k;
}

void sort_canonical(std::vector<Point>& pts) {
    std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) { return morton_key(a) < morton_key(b); });
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
}

namespace {
constexpr int kMaxLevels = 18;

struct OccupancyModels {
    BitModel bit[kMaxLevels][4][4];  // [level][child slot][occupied siblings so far]
};

int root_level(int w, int h) {
    int L = 0;
    while ((1 << L) < std::max(w, h)) ++L;
    return L;
}

// Children of node (x0, y0, level) that intersect the w x h grid, Z order.
int children(int x0, int y0, int level, int w, int h, int cx[4], int cy[4]) {
    int half = 1 << (level - 1), n = 0;
    for (int c = 0; c < 4; ++c) {
        int x = x0 + (c & 1) * half, y = y0 + (c >> 1) * half;
        if (x < w && y < h) { cx[n] = x; cy[n] = y; ++n; }
    }
    return n;
}
}  // namespace

void encode_positions(RangeEncoder& rc, const std::vector<Point>& pts, int w, int h) {
    auto m = std::make_unique<OccupancyModels>();
    // Recursive over ranges of the Morton-sorted list: the points of a node
    // are a contiguous run.
    struct Rec {
        RangeEncoder& rc;
        OccupancyModels& m;
        const std::vector<Point>& pts;
        int w, h;
        void node(int x0, int y0, int level, size_t lo, size_t hi) {
            if (level == 0) return;
            int cx[4], cy[4];
            int n = children(x0, y0, level, w, h, cx, cy);
            int half = 1 << (level - 1);
            size_t pos = lo;
            int occupied = 0;
            for (int c = 0; c < n; ++c) {
                size_t end = pos;
                while (end < hi && pts[end][0] >= cx[c] && pts[end][0] < cx[c] + half &&
                       pts[end][1] >= cy[c] && pts[end][1] < cy[c] + half)
                    ++end;
                bool occ = end > pos;
                bool implied = (c == n - 1 && occupied == 0);
                if (!implied) rc.encode(m.bit[level][c][std::min(occupied, 3)], occ);
                if (occ) {
                    ++occupied;
                    node(cx[c], cy[c], level - 1, pos, end);
                }
                pos = end;
            }
        }
    } rec{rc, *m, pts, w, h};
    if (!pts.empty()) rec.node(0, 0, root_level(w, h), 0, pts.size());
}

bool decode_positions(RangeDecoder& rc, size_t count, int w, int h, std::vector<Point>& out) {
    out.clear();
    out.reserve(count);
    auto m = std::make_unique<OccupancyModels>();
    struct Rec {
        RangeDecoder& rc;
        OccupancyModels& m;
        std::vector<Point>& out;
        size_t count;
        int w, h;
        bool ok = true;
        void node(int x0, int y0, int level) {
            if (!ok) return;
            if (level == 0) {
                if (out.size() >= count || rc.overrun()) { ok = false; return; }
                out.push_back({x0, y0});
                return;
            }
            int cx[4], cy[4];
            int n = children(x0, y0, level, w, h, cx, cy);
            int occupied = 0;
            for (int c = 0; c < n && ok; ++c) {
                bool implied = (c == n - 1 && occupied == 0);
                bool occ = implied ? true : rc.decode(m.bit[level][c][std::min(occupied, 3)]) != 0;
                if (occ) {
                    ++occupied;
                    node(cx[c], cy[c], level - 1);
                }
            }
        }
    } rec{rc, *m, out, count, w, h};
    if (count > 0) rec.node(0, 0, root_level(w, h));
    return rec.ok && out.size() == count;
}

}  // namespace gtri
