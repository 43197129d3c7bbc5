// Farthest point sampling (paper §3.1) on the geodesic engine: each new
// sample is the pixel farthest from the current ones, U then updated by one
// local wave.
#pragma once
#include <cstdint>
#include <vector>

#include "geodesic/fast_marching.h"
#include "common/position_grid.h"

namespace gtri {

// Maximum of a per-pixel value over the grid, kept up to date under local
// changes: blocks of 16x16 pixels under a tournament tree.
class GridMaxTracker {
public:
    // `lattice_shift` > 0: only the pixels of that position lattice
    // (position_grid.h) count.
    GridMaxTracker(int w, int h, int lattice_shift = 0);
    void rebuild(const PixelVector<double>& values);
    // Re-reads the blocks holding these pixels.
    void update(const PixelVector<double>& values, const std::vector<int32_t>& pixels);
    // Pixel of the largest value (the smallest index among equals).
    int32_t argmax() const { return tree_idx_[1]; }
private:
    void refresh_block(const PixelVector<double>& values, int b);
    void lift(int leaf);
    int w_, h_, bw_, bh_, leaves_;
    PositionGrid lattice_;
    std::vector<double> tree_val_;
    std::vector<int32_t> tree_idx_;
    std::vector<uint32_t> stamp_;
    uint32_t now_ = 0;
};

// Seeds the engine with `initial`, then adds farthest points until `count`
// seeds in all. Returns the seeds (pixel indices) in insertion order; their
// labels are their positions in that order.
std::vector<int32_t> farthest_point_sampling(GeodesicEngine& engine, const std::vector<int32_t>& initial,
                                             int count);

}  // namespace gtri
