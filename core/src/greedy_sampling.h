// Error-driven vertex selection (beyond the paper; see issue "coding
// efficiency"): the paper's farthest points follow the metric, not the
// approximation error. Here, starting from a few geodesic farthest points,
// each round fits the spline on the Delaunay triangulation of the current
// vertices and adds, in the worst-fitted triangles, the pixel of largest
// error. The insertion order is kept, so every prefix is a vertex set.
#pragma once
#include <cstdint>
#include <vector>

namespace gtri {

// `initial`: pixel indices to start from (the corners first). Returns up to
// `count` pixel indices in insertion order.
std::vector<int32_t> error_driven_sampling(const std::vector<const float*>& planes, int w, int h,
                                           const std::vector<int32_t>& initial, int count);

}  // namespace gtri
