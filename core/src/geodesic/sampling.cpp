#include "geodesic/sampling.h"

#include <algorithm>
#include <limits>

namespace gtri {

static constexpr int kBlock = 16;

GridMaxTracker::GridMaxTracker(int w, int h, int lattice_shift) : w_(w), h_(h), lattice_(w, h, lattice_shift) {
    bw_ = (w + kBlock - 1) / kBlock;
    bh_ = (h + kBlock - 1) / kBlock;
    leaves_ = 1;
    while (leaves_ < bw_ * bh_) leaves_ *= 2;
    tree_val_.assign(size_t(2 * leaves_), -std::numeric_limits<double>::infinity());
    tree_idx_.assign(size_t(2 * leaves_), std::numeric_limits<int32_t>::max());
    stamp_.assign(size_t(bw_ * bh_), 0);
}

static inline bool better(double v, int32_t i, double bv, int32_t bi) {
    return v > bv || (v == bv && i < bi);
}

void GridMaxTracker::refresh_block(const PixelVector<double>& values, int b) {
    const int bx = b % bw_, by = b / bw_;
    double best = -std::numeric_limits<double>::infinity();
    int32_t bi = std::numeric_limits<int32_t>::max();
    for (int y = by * kBlock; y < std::min(h_, (by + 1) * kBlock); ++y)
        for (int x = bx * kBlock; x < std::min(w_, (bx + 1) * kBlock); ++x) {
            if (lattice_.shift > 0 && !lattice_.holds(x, y)) continue;
            int32_t i = y * w_ + x;
            if (better(values[size_t(i)], i, best, bi)) {
                best = values[size_t(i)];
                bi = i;
            }
        }
    tree_val_[size_t(leaves_ + b)] = best;
    tree_idx_[size_t(leaves_ + b)] = bi;
}

void GridMaxTracker::lift(int node) {
    for (node /= 2; node >= 1; node /= 2) {
        int l = 2 * node, r = l + 1;
        bool left = better(tree_val_[size_t(l)], tree_idx_[size_t(l)], tree_val_[size_t(r)], tree_idx_[size_t(r)]);
        tree_val_[size_t(node)] = left ? tree_val_[size_t(l)] : tree_val_[size_t(r)];
        tree_idx_[size_t(node)] = left ? tree_idx_[size_t(l)] : tree_idx_[size_t(r)];
    }
}

void GridMaxTracker::rebuild(const PixelVector<double>& values) {
    for (int b = 0; b < bw_ * bh_; ++b) refresh_block(values, b);
    for (int node = leaves_ - 1; node >= 1; --node) {
        int l = 2 * node, r = l + 1;
        bool left = better(tree_val_[size_t(l)], tree_idx_[size_t(l)], tree_val_[size_t(r)], tree_idx_[size_t(r)]);
        tree_val_[size_t(node)] = left ? tree_val_[size_t(l)] : tree_val_[size_t(r)];
        tree_idx_[size_t(node)] = left ? tree_idx_[size_t(l)] : tree_idx_[size_t(r)];
    }
}

void GridMaxTracker::update(const PixelVector<double>& values, const std::vector<int32_t>& pixels) {
    ++now_;
    for (int32_t p : pixels) {
        int b = (p / w_) / kBlock * bw_ + (p % w_) / kBlock;
        if (stamp_[size_t(b)] == now_) continue;
        stamp_[size_t(b)] = now_;
        refresh_block(values, b);
        lift(leaves_ + b);
    }
}

std::vector<int32_t> farthest_point_sampling(GeodesicEngine& engine, const std::vector<int32_t>& initial,
                                             int count) {
    std::vector<int32_t> seeds = initial;
    std::vector<int32_t> labels(initial.size());
    for (size_t i = 0; i < labels.size(); ++i) labels[i] = int32_t(i);
    engine.clear();
    engine.add_seeds(seeds, labels);
    GridMaxTracker tracker(engine.width(), engine.height());
    tracker.rebuild(engine.distance());
    const int limit = std::min<int64_t>(count, int64_t(engine.width()) * engine.height());
    while (int(seeds.size()) < limit) {
        int32_t p = tracker.argmax();
        if (!(engine.distance()[size_t(p)] > 0)) break;  // every pixel is a seed
        engine.add_seed(p, int32_t(seeds.size()));
        seeds.push_back(p);
        tracker.update(engine.distance(), engine.last_wave());
    }
    return seeds;
}

}  // namespace gtri
