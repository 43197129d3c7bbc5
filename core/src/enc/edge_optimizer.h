// Data-dependent edge flips (beyond the paper): a Delaunay mesh does not know
// the image, so an edge is flipped when the other diagonal of its
// quadrilateral fits the pixels better with the current vertex values. The
// flips are paid for in the connectivity code (flip_coder.h).
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "common/mesh.h"
#include "enc/plane_moments.h"

namespace gtri {

// Edges that must stay (the structure's segments), by their ends' pixel
// indices y * width + x, whatever the vertices' order.
struct LockedEdges {
    int width = 0;
    std::vector<uint64_t> keys;  // sorted
    static uint64_t key(int width, const Point& a, const Point& b) {
        uint64_t i = uint64_t(a[1]) * uint64_t(width) + uint64_t(a[0]);
        uint64_t j = uint64_t(b[1]) * uint64_t(width) + uint64_t(b[0]);
        if (i > j) std::swap(i, j);
        return (i << 32) | j;
    }
    void add(const Point& a, const Point& b) { keys.push_back(key(width, a, b)); }
    void finish() { std::sort(keys.begin(), keys.end()); }
    bool contains(const Point& a, const Point& b) const {
        return std::binary_search(keys.begin(), keys.end(), key(width, a, b));
    }
};

// Greedy passes over the interior edges; `values[c][v]` are the vertex values
// of channel c. Returns the number of flips made. The mesh stays valid.
// `locked`: edges never flipped away.
size_t optimize_edges_for_fit(TriMesh& mesh, const PlaneMoments& moments,
                              const std::vector<std::vector<double>>& values, int passes,
                              const LockedEdges* locked = nullptr);

}  // namespace gtri
