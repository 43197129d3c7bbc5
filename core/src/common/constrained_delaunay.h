// The constrained Delaunay triangulation of integer points with segments
// that must be edges (issue 37's structure stage): CGAL's, exact
// predicates, no constructions (segments that cross are refused, not
// split at a constructed point; one through a point is split there). The encoder's only: a file codes the
// mesh as flips from the plain Delaunay triangulation, so a decoder never
// builds this one.
#pragma once
#include <array>
#include <vector>

#include "common/mesh.h"

namespace gtri {

// Triangulates `points` (indices = positions in the vector) with every
// segment (a pair of indices) an edge, or where it runs through points,
// its pieces between them. False if the points are fewer than 3, all
// collinear or repeated, or a segment is not a pair of distinct points or
// crosses another. `constrained`, if given, gets the mesh's edges that are
// segments or their pieces.
bool constrained_delaunay_triangulate(const std::vector<Point>& points,
                                      const std::vector<std::array<int32_t, 2>>& segments, TriMesh& mesh,
                                      std::vector<std::array<int32_t, 2>>* constrained = nullptr);

}  // namespace gtri
