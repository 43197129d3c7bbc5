// Data-dependent edge flips (beyond the paper): a Delaunay mesh does not know
// the image, so an edge is flipped when the other diagonal of its
// quadrilateral fits the pixels better with the current vertex values. The
// flips are paid for in the connectivity code (flip_coder.h).
#pragma once
#include <vector>

#include "common/mesh.h"
#include "enc/plane_moments.h"

namespace gtri {

// Greedy passes over the interior edges; `values[c][v]` are the vertex values
// of channel c. Returns the number of flips made. The mesh stays valid.
size_t optimize_edges_for_fit(TriMesh& mesh, const PlaneMoments& moments,
                              const std::vector<std::vector<double>>& values, int passes);

}  // namespace gtri
