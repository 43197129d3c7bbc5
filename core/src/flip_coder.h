// Connectivity as edge flips away from the Euclidean Delaunay triangulation
// (paper §4.2). The decoder rebuilds the Delaunay triangulation and applies
// the flips in the order coded. Each flip names an edge (a, b) of the current
// mesh: a as a signed step from the previous flip's a (flips of one Lawson
// sweep are local), b as its rank among a's neighbours in index order.
#pragma once
#include <array>
#include <vector>

#include "mesh.h"
#include "range_coder.h"

namespace gtri {

struct FlipModels {
    SIntModel vertex_step;
    UIntModel rank[2];  // context: previous rank was 0 or not
};

// `flips` are edges to flip, in decoder order, each present in `mesh` at its
// turn. `mesh` is modified (ends as the target mesh).
bool encode_flips(RangeEncoder& rc, TriMesh& mesh, const std::vector<std::array<int32_t, 2>>& flips);
bool decode_flips(RangeDecoder& rc, TriMesh& mesh, size_t count);

}  // namespace gtri
