// Vertex relocation (beyond the paper): the sampling places each vertex
// where the error was largest when it came, not where the finished mesh
// needs it. Each interior vertex moves one pixel at a time to the
// neighbouring pixel that lowers the squared error of its star most (the
// connectivity and the other vertices' values held), while its star stays
// a valid fan. Positions are coded at pixel precision anyway, so a move
// costs no bits of its own.
#pragma once
#include <vector>

#include "common/mesh.h"
#include "enc/plane_moments.h"
#include "format/wedges.h"

namespace gtri {

// Moves interior vertices of `mesh` (a triangulation of the pixel
// rectangle of `moments`; border vertices stay) in up to `passes` passes
// over the vertices in index order, at most `steps` one-pixel moves per
// vertex and pass; a move must lower the star's error by the fraction
// `min_gain`, and a vertex whose star fits to rounding stays. `values[c][v]`
// are the vertex values of channel c (a moved vertex's are set to their best
// for its new position, as the moves are judged). Up to four channels (more:
// no move). Returns the number of moves made; the mesh stays a valid
// triangulation with distinct vertices, its connectivity unchanged.
// `shift` > 0: the vertices lie on that position lattice (position_grid.h)
// and move by one lattice step to lattice points.
// `wedges` non-null: the spline has sharp edges (wedges.h, built on `mesh`,
// which relocation does not change topologically): `values[c]` are per
// unknown, each star is judged with the spline's jumps, and each wedge of a
// moved vertex takes its own best value.
size_t relocate_vertices(TriMesh& mesh, const PlaneMoments& moments, std::vector<std::vector<double>>& values,
                         int passes, int steps, double min_gain, int shift = 0, const Wedges* wedges = nullptr);

}  // namespace gtri
