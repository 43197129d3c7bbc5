// Error-driven vertex selection (beyond the paper; see issue "coding
// efficiency"): the paper's farthest points follow the metric, not the
// approximation error. Here, starting from a few geodesic farthest points,
// each round fits the spline on the Delaunay triangulation of the current
// vertices and adds, in the worst-fitted triangles, the pixel of largest
// error. The insertion order is kept, so every prefix is a vertex set.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "enc/plane_moments.h"

namespace gtri {

// `initial`: pixel indices to start from (the corners first). Returns up to
// `count` pixel indices in insertion order.
// `edge_threshold` > 0: the fits have sharp edges (sharp_edges.h), and a new
// vertex near a step is moved onto it (the pixel of largest gradient within
// 2 px), so chains of vertices run along steps and the sharp edges between
// them follow the step instead of zig-zagging across it.
// `threads` > 1: each round's per-triangle work on that many threads (the
// same samples).
// `shift` > 0: every vertex on that position lattice (position_grid.h): the
// initial points and each new vertex go to the nearest free lattice point.
// `constraints` (pairs of pixel indices, shift 0 only): segments that are
// edges of every round's mesh once both their ends are vertices (a
// constrained Delaunay triangulation, constrained_delaunay.h), so the
// vertices fill the regions between them.
std::vector<int32_t> error_driven_sampling(const PlaneMoments& moments, const std::vector<int32_t>& initial,
                                           int count, double edge_threshold = 0.0, int threads = 1, int shift = 0,
                                           const std::vector<std::array<int32_t, 2>>* constraints = nullptr);

}  // namespace gtri
