// Which mesh edges become sharp (the spline jumps across them). Encoder only.
//
// Evidence: fit every triangle on its own (a linear function per triangle,
// least squares over its pixels) and measure how far the fits of the two
// triangles of an edge disagree along it. A smooth region gives fits that
// nearly agree; an image edge running along the mesh edge gives a jump. Edges
// whose jump passes `threshold` (unit value range, RMS over the edge and the
// channels) are sharp, minus those that would split no fan (a lone interior
// edge whose ends touch no other sharp edge changes nothing and costs bits).
#pragma once
#include <cstdint>
#include <vector>

#include "common/mesh.h"
#include "enc/plane_moments.h"

namespace gtri {

// (threads > 1: the triangles' local fits on that many threads, the same edges.)
std::vector<uint8_t> choose_sharp_edges(const TriMesh& m, const PlaneMoments& moments, double threshold,
                                        int threads = 1);

}  // namespace gtri
