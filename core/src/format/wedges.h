// Sharp edges and the wedges they cut vertex fans into (format version 2).
//
// A subset of the interior edges is sharp: the spline may jump across them.
// Around a vertex the sharp edges split its fan of triangles into wedges and
// every wedge has its own value; a vertex with no sharp edge (or, inside the
// image, only one) keeps one value, as in version 1. The values are
// "unknowns": 0..V-1 are the vertices' primary values (the wedge holding the
// vertex's smallest triangle, which is also the value of the vertex's own
// pixel), V.. are the extra wedges, vertex by vertex, each vertex's wedges
// by their smallest triangle. Triangles are compared by their sorted vertex
// triple, so the numbering depends only on the mesh, never on storage order.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "format/coefficient_coder.h"
#include "common/mesh.h"

namespace gtri {

using Edge = std::array<int32_t, 2>;  // (a, b) with a < b

// The interior edges of `m` (shared by two triangles), sorted: the order the
// sharp flags are coded in.
std::vector<Edge> interior_edges(const TriMesh& m);

// The API's Mesh of `m` with its sharp edges listed (what encoder stats and
// the decoder report).
Mesh to_mesh_with_sharp_edges(const TriMesh& m, const std::vector<uint8_t>& sharp);

struct Wedges {
    int unknowns = 0;                            // V + extra wedges
    std::vector<std::array<int32_t, 3>> corner;  // per triangle: unknown at each corner
    std::vector<int32_t> vertex_of;              // per unknown: its vertex
};

// `sharp[i]` flags interior_edges(m)[i]. Empty `sharp`: no sharp edge, every
// corner is its vertex (the version 1 spline).
Wedges build_wedges(const TriMesh& m, const std::vector<uint8_t>& sharp);

// Unknowns joined when they are corners of one triangle: the neighbours a
// value is predicted from (never across a sharp edge).
// Each list in increasing order.
VertexGraph unknown_graph(const Wedges& w);
// The part of it the coefficient decoder reads: each unknown's neighbours
// with smaller numbers, in no particular order (the prediction is a sum, a
// minimum and a maximum of integers, so it is the same as from the whole
// graph).
VertexGraph earlier_neighbour_graph(const Wedges& w);

}  // namespace gtri
