// Triangle mesh with adjacency: the working representation of a triangulation
// of the pixel-centre rectangle. Triangles have positive orientation in (x, y)
// (counter-clockwise with y up; clockwise on screen, where y points down).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "common/geometry.h"
#include "gtri/codec.h"

namespace gtri {

struct TriMesh {
    std::vector<Point> vertices;
    std::vector<std::array<int32_t, 3>> tris;
    // nbr[t][i]: triangle across the edge opposite tris[t][i], -1 on the boundary.
    std::vector<std::array<int32_t, 3>> nbr;
    // vtri[v]: one triangle incident to v (kept up to date by flip()).
    std::vector<int32_t> vtri;

    // Rebuilds nbr from tris. Returns false if an edge is shared by more than
    // two triangles or twice in the same direction (not a manifold mesh).
    bool build_adjacency();
    // Edge (t, i) is the edge opposite vertex tris[t][i]. Flips it to the other
    // diagonal of its quadrilateral; requires a strictly convex quadrilateral.
    bool can_flip(int t, int i) const;
    void flip(int t, int i);
    // flip(t, i), carrying a per-half-edge tag along: tag[t][k] belongs to
    // the edge opposite tris[t][k] and moves with that edge; the new
    // diagonal's two halves get `diagonal`. (The flip coder marks the edges
    // a round created this way instead of looking them up by vertex pair.)
    void flip(int t, int i, std::vector<std::array<uint8_t, 3>>& tag, uint8_t diagonal);
    // The quadrilateral of interior edge (t, i): t = (a, b, c) from corner i,
    // u the triangle across, j the corner of u opposite the edge (vertex d).
    // False on the border.
    struct Quad {
        int t, i, u, j;
        int32_t a, b, c, d;
    };
    bool quad(int t, int i, Quad& q) const;
    // can_flip for a quadrilateral from quad().
    bool is_strictly_convex(const Quad& q) const;
    // Finds the edge (a, b): triangle t and index i of the vertex opposite it.
    bool find_edge(int a, int b, int& t, int& i) const;
    // An interior edge (a < b) with the half-edge it was listed from: edge
    // `he % 3` of triangle `he / 3`.
    struct ListedEdge {
        int32_t a, b, he;
    };
    // The interior edges sorted by (a, b): bucketed by a, so linear in the
    // edge count (the flip rounds list them once a round).
    void list_interior_edges(std::vector<ListedEdge>& out) const;
    // find_edge(e.a, e.b), the same triangle and index, without its walk
    // around e.a while the edge is still where it was listed (flips move
    // few edges). `on_border` is border_vertices().
    bool find_listed_edge(const ListedEdge& e, const std::vector<uint8_t>& on_border, int& t, int& i) const;
    // Per vertex: 1 if it lies on a boundary edge (flips never change these).
    std::vector<uint8_t> border_vertices() const;
    // The vertices joined to v by an edge, in increasing index order.
    void neighbors(int v, std::vector<int32_t>& out) const;
    // Every vertex's triangles, compressed: those of v are
    // list[start[v] .. start[v + 1]), in increasing order.
    void vertex_triangles(std::vector<uint32_t>& start, std::vector<int32_t>& list) const;

    // Canonical form: each triangle rotated to start at its smallest vertex,
    // the list sorted. Equal meshes have equal canonical lists.
    std::vector<std::array<int32_t, 3>> canonical_triangles() const;
    // Rotates each triangle (and its nbr row) to start at its smallest vertex,
    // in place. The rasteriser's arithmetic follows the corner order, so the
    // decoder does this before rendering: the same pixels, bit for bit,
    // whatever order of corners CGAL and the flips left.
    void rotate_to_smallest_vertex();
    Mesh to_mesh() const;

    // Validity of a triangulation of the rectangle [0,w-1]x[0,h-1]: positive
    // area, manifold, Euler V - E + F = 1, boundary = rectangle, every vertex used.
    bool is_valid_rectangle_triangulation(int w, int h) const;
    int boundary_vertex_count() const;

};

}  // namespace gtri
