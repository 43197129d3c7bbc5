#include "format/position_coder.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>

namespace gtri {

namespace {
constexpr int kMaxLevels = 18;
constexpr int kNeighbourContexts = 4;

// exp(-x) for x >= 0 from IEEE basic operations only (halvings, a short
// series, squarings), so that the decoder's model start is bit-identical on
// every machine; libm's exp may differ in the last place between platforms,
// and one flipped rounding below would desynchronise the stream.
double exp_neg(double x) {
    if (!(x < 64.0)) return 0.0;
    int halvings = 0;
    while (x > 1.0 / 16.0) {
        x *= 0.5;
        ++halvings;
    }
    double e = 1.0;  // Taylor series of exp(-x) to x^7, |x| <= 1/16
    for (int k = 7; k >= 1; --k) e = 1.0 - (x / double(k)) * e;
    for (int i = 0; i < halvings; ++i) e *= e;
    return e;
}

struct OccupancyModels {
    // [level][child slot][occupied siblings so far][occupied neighbours]
    BitModel bit[kMaxLevels][4][4][kNeighbourContexts];
    OccupancyModels() = default;
    // Version 3: the models start between 1/2 and what `count` vertices
    // spread as a Poisson process over w x h pixels would give, `weight`
    // (0..1) of the way. At low rates hundreds of models would otherwise
    // each pay to learn their probability; the geodesic samples are close
    // to the Poisson start, the clustered error-driven ones less so, so the
    // encoder picks the weight.
    OccupancyModels(size_t count, int w, int h, double weight) {
        const double density = double(count) / (double(w) * double(h));
        for (int l = 1; l < kMaxLevels; ++l) {
            // A child of a level-l node is a cell of 4^(l-1) pixels.
            const double p = 1.0 - exp_neg(density * std::ldexp(1.0, 2 * (l - 1)));
            for (int c = 0; c < 4; ++c)
                for (int o = 0; o < 4; ++o) {
                    // With no sibling occupied yet, one of the remaining
                    // 4 - c children must be (the parent is occupied).
                    double none = 1.0;  // (1 - p)^(4 - c)
                    for (int k = c; k < 4; ++k) none *= 1.0 - p;
                    const double rest = 1.0 - none;
                    const double poisson = o > 0 ? p : rest > 0 ? std::min(1.0, p / rest) : 1.0;
                    const double occ = weight * poisson + (1.0 - weight) * 0.5;
                    const int p0 = int(std::lround(4096.0 * (1.0 - occ)));
                    for (int n = 0; n < kNeighbourContexts; ++n) bit[l][c][o][n].p0 = uint16_t(std::clamp(p0, 31, 4096 - 31));
                }
        }
    }
};

// Version 3: the prior weight is one of these, coded as 2 raw bits.
constexpr double kPriorWeights[4] = {0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0};

// Which cells of each level are known to hold a vertex (version 3). The
// traversal is depth first in Z order, so when a cell's bit is coded every
// cell of its level with a smaller Morton code is decided, among them its
// left, upper and upper-left neighbours: their occupancy is context.
class OccupancyMaps {
public:
    OccupancyMaps(int w, int h, int levels, bool enabled) {
        if (!enabled) return;
        for (int l = 0; l < levels; ++l) {
            const int cw = ((w - 1) >> l) + 1, ch = ((h - 1) >> l) + 1;
            cols_.push_back(cw);
            bits_.emplace_back((size_t(cw) * size_t(ch) + 63) / 64, 0);
        }
    }
    // Cell (x, y) in pixels, side 2^level.
    int neighbours(int x, int y, int level) const {
        if (bits_.empty()) return 0;
        const int cx = x >> level, cy = y >> level;
        return get(level, cx - 1, cy) + get(level, cx, cy - 1) + get(level, cx - 1, cy - 1);
    }
    void mark(int x, int y, int level) {
        if (bits_.empty()) return;
        const size_t i = size_t(y >> level) * size_t(cols_[size_t(level)]) + size_t(x >> level);
        bits_[size_t(level)][i >> 6] |= uint64_t(1) << (i & 63);
    }

private:
    int get(int level, int cx, int cy) const {
        if (cx < 0 || cy < 0) return 0;
        const size_t i = size_t(cy) * size_t(cols_[size_t(level)]) + size_t(cx);
        return int((bits_[size_t(level)][i >> 6] >> (i & 63)) & 1u);
    }
    std::vector<int> cols_;
    std::vector<std::vector<uint64_t>> bits_;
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

namespace {
void encode_tree(RangeEncoder& rc, const std::vector<Point>& pts, int w, int h, bool v3, double weight) {
    auto m = v3 ? std::make_unique<OccupancyModels>(pts.size(), w, h, weight) : std::make_unique<OccupancyModels>();
    OccupancyMaps maps(w, h, root_level(w, h), v3);
    // Recursive over ranges of the Morton-sorted list: the points of a node
    // are a contiguous run.
    struct Rec {
        RangeEncoder& rc;
        OccupancyModels& m;
        OccupancyMaps& maps;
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
                if (!implied) rc.encode(m.bit[level][c][std::min(occupied, 3)][maps.neighbours(cx[c], cy[c], level - 1)], occ);
                if (occ) {
                    ++occupied;
                    maps.mark(cx[c], cy[c], level - 1);
                    node(cx[c], cy[c], level - 1, pos, end);
                }
                pos = end;
            }
        }
    } rec{rc, *m, maps, pts, w, h};
    if (!pts.empty()) rec.node(0, 0, root_level(w, h), 0, pts.size());
}
}  // namespace

namespace {
// The points' (in canonical order) coarse coordinates on the lattice, in
// the coarse Morton order the tree needs (false: a point off the lattice).
bool to_lattice(const std::vector<Point>& pts, const PositionGrid& grid, std::vector<Point>& coarse) {
    coarse.clear();
    coarse.reserve(pts.size());
    for (const Point& p : pts) {
        if (!grid.holds(p[0], p[1])) return false;
        coarse.push_back(grid.to_coarse(p));
    }
    if (!grid.keeps_morton_order()) sort_canonical(coarse);
    return true;
}
}  // namespace

int choose_position_prior(const std::vector<Point>& sorted, int w, int h, int shift) {
    if (shift > 0) {
        const PositionGrid grid(w, h, shift);
        std::vector<Point> coarse;
        if (!to_lattice(sorted, grid, coarse)) return 0;
        return choose_position_prior(coarse, grid.coarse_w(), grid.coarse_h(), 0);
    }
    const std::vector<Point>& pts = sorted;
    // Try each prior weight, keep the shortest code.
    int best = 0;
    size_t best_size = SIZE_MAX;
    for (int k = 0; k < 4; ++k) {
        std::vector<uint8_t> scratch;
        RangeEncoder trial(scratch);
        encode_tree(trial, pts, w, h, true, kPriorWeights[k]);
        trial.finish();
        if (scratch.size() < best_size) {
            best_size = scratch.size();
            best = k;
        }
    }
    return best;
}

bool encode_positions(RangeEncoder& rc, const std::vector<Point>& pts, int w, int h, bool v3, int prior,
                      int shift) {
    if (!v3) {
        if (shift >= 0) return false;
        encode_tree(rc, pts, w, h, false, 0.0);
        return true;
    }
    if (shift > kMaxPositionShift) return false;
    if (shift >= 0) {
        // Version 7: the lattice first, then the tree over its coarse points.
        rc.encode_direct(uint32_t(shift), 2);
        const PositionGrid grid(w, h, shift);
        std::vector<Point> coarse;
        if (!to_lattice(pts, grid, coarse)) return false;
        return encode_positions(rc, coarse, grid.coarse_w(), grid.coarse_h(), true, prior, -1);
    }
    if (prior < 0 || prior > 3) prior = choose_position_prior(pts, w, h);
    rc.encode_direct(uint32_t(prior), 2);
    encode_tree(rc, pts, w, h, true, kPriorWeights[prior]);
    return true;
}

namespace {
// The tree's points, each through `to_point` (a lattice's coarse coordinates
// to pixels) as it is pushed; `sink` hears of every kSinkBatch of them.
constexpr size_t kSinkBatch = 1024;
template <class ToPoint>
bool decode_tree(RangeDecoder& rc, size_t count, int w, int h, bool v3, std::vector<Point>& out,
                 ToPoint&& to_point, const PositionSink* sink) {
    out.clear();
    // A streaming sink reads the points while more arrive, so their storage
    // must not move; otherwise the vector grows with the points decoded, so
    // that a count claimed in a damaged file costs no memory by itself.
    out.reserve(sink ? count : std::min(count, size_t(1) << 16));
    const double weight = v3 ? kPriorWeights[rc.decode_direct(2) & 3u] : 0.0;
    auto m = v3 ? std::make_unique<OccupancyModels>(count, w, h, weight) : std::make_unique<OccupancyModels>();
    OccupancyMaps maps(w, h, root_level(w, h), v3);
    struct Rec {
        RangeDecoder& rc;
        OccupancyModels& m;
        OccupancyMaps& maps;
        std::vector<Point>& out;
        ToPoint& to_point;
        const PositionSink* sink;
        size_t count;
        int w, h;
        bool ok = true;
        void node(int x0, int y0, int level) {
            if (!ok) return;
            if (level == 0) {
                if (out.size() >= count || rc.overrun()) { ok = false; return; }
                // (With a sink, reserve(count) above: the storage does not move.)
                out.push_back(to_point(Point{x0, y0}));
                if (sink && out.size() % kSinkBatch == 0) (*sink)(out.data(), out.size());
                return;
            }
            int cx[4], cy[4];
            int n = children(x0, y0, level, w, h, cx, cy);
            int occupied = 0;
            for (int c = 0; c < n && ok; ++c) {
                bool implied = (c == n - 1 && occupied == 0);
                bool occ = implied ? true
                                   : rc.decode(m.bit[level][c][std::min(occupied, 3)]
                                                    [maps.neighbours(cx[c], cy[c], level - 1)]) != 0;
                if (occ) {
                    ++occupied;
                    maps.mark(cx[c], cy[c], level - 1);
                    node(cx[c], cy[c], level - 1);
                }
            }
        }
    } rec{rc, *m, maps, out, to_point, sink, count, w, h};
    if (count > 0) rec.node(0, 0, root_level(w, h));
    return rec.ok && out.size() == count;
}
}  // namespace

bool decode_positions(RangeDecoder& rc, size_t count, int w, int h, bool v3, std::vector<Point>& out, int* shift,
                      const PositionSink* sink) {
    if (!shift) return decode_tree(rc, count, w, h, v3, out, [](const Point& p) { return p; }, sink);
    if (!v3) return false;
    *shift = int(rc.decode_direct(2) & 3u);
    const PositionGrid grid(w, h, *shift);
    if (uint64_t(count) > uint64_t(grid.coarse_w()) * uint64_t(grid.coarse_h())) return false;
    // The coarse tree's order is the canonical one unless a clamp moved the
    // last column or row: then the points are sorted by their pixel
    // positions at the end (and only then does the sink hear of them).
    const bool in_order = grid.keeps_morton_order();
    if (!decode_tree(rc, count, grid.coarse_w(), grid.coarse_h(), true, out,
                     [&](const Point& c) { return grid.to_fine(c); }, in_order ? sink : nullptr))
        return false;
    if (!in_order) sort_canonical(out);
    return out.size() == count;
}

}  // namespace gtri
