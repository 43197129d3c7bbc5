// Geodesic farthest point seeds drawn on a grid of half the resolution: the
// fast marching and the metric cost a quarter, at seeds about 20 pixels
// apart (count/6 of bits/7 samples) where the half grid still resolves them.
// Used by the fastest effort, for its time; above 2^23 pixels on a
// quarter-resolution grid (docs/ENCODER.md, "Efforts").
#pragma once
#include <cstdint>
#include <vector>

namespace gtri {

// Up to `count` farthest points (corners first, the paper's border rule) of
// the metric with anisotropy `alpha` on the 2x2 means of `planes` (w x h),
// as pixel indices of the full grid in insertion order. The half grid's
// corners map to the image's, its samples to the nearest pixel of the same
// relative position. Empty when the half grid is too small to be worth it
// (fewer than 2 x 2 cells, or fewer cells than `count`).
// The same on the grid of factor x factor means (factor >= 2).
std::vector<int32_t> coarse_farthest_points(const std::vector<const float*>& planes, int w, int h, double alpha,
                                            int count, int factor);
std::vector<int32_t> half_resolution_farthest_points(const std::vector<const float*>& planes, int w, int h,
                                                     double alpha, int count);

}  // namespace gtri
