// Euclidean Delaunay triangulation of integer points, made unique: CGAL builds
// it (exact predicates), then Lawson flips with the perturbed in-circle test of
// geometry.h settle every cocircular tie the same way on every machine.
#pragma once
#include <vector>

#include "mesh.h"

namespace gtri {

// Triangulates `points` (indices = positions in the vector). Returns false if
// the points are all collinear or fewer than 3.
bool delaunay_triangulate(const std::vector<Point>& points, TriMesh& mesh);
// Its first stage: CGAL's triangulation, with the adjacency build_adjacency()
// would give its triangles (read off CGAL's), before the canonical flips.
bool cgal_delaunay_triangulate(const std::vector<Point>& points, TriMesh& mesh);

// Is edge (t, i) locally Delaunay under the perturbed predicate?
bool is_locally_delaunay(const TriMesh& mesh, int t, int i);

// Lawson flips until every edge is locally Delaunay. If `flipped` is given,
// each flip's new edge (as a vertex pair) is appended in order. Returns the
// number of flips.
size_t lawson_to_delaunay(TriMesh& mesh, std::vector<std::array<int32_t, 2>>* flipped = nullptr);

}  // namespace gtri
