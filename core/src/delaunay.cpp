#include "delaunay.h"

#include <algorithm>

// Before any CGAL header: CGAL's blocks come from a CgalArena when one is alive.
#include "cgal_arena.h"
#define CGAL_ALLOCATOR(T) gtri::CgalArenaAllocator<T>

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include "position_coder.h"

namespace gtri {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int32_t, Kernel>;
// Faces carry their index in the mesh, so the adjacency is read off CGAL's
// (a third of the Delaunay stage's cost when rebuilt from the triangles).
using Fb = CGAL::Triangulation_face_base_with_info_2<int32_t, Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using DT = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
}  // namespace

bool cgal_delaunay_triangulate(const std::vector<Point>& points, TriMesh& mesh) {
    mesh.vertices = points;
    mesh.tris.clear();
    if (points.size() < 3) return false;
    // About two faces a vertex. Below 4 MiB (the huge-page threshold) the
    // arena would only add a large zeroed chunk to every small triangulation.
    const size_t expected = (2 * points.size() + 64) * sizeof(Tds::Face) + (points.size() + 64) * sizeof(Tds::Vertex);
    std::unique_ptr<CgalArena> arena;
    if (expected >= (size_t(4) << 20)) arena = std::make_unique<CgalArena>(expected + expected / 16);
    DT dt;
    bool morton_order = true;
    for (size_t i = 1; i < points.size() && morton_order; ++i)
        morton_order = morton_key(points[i - 1]) < morton_key(points[i]);
    if (morton_order) {
        // The codec's canonical order is spatially coherent already: each
        // point is located from the last one's face, without CGAL's spatial
        // sort and its copy of the input (a sixth of the stage at 4096²).
        DT::Face_handle hint;
        for (size_t i = 0; i < points.size(); ++i) {
            const DT::Vertex_handle v = dt.insert(DT::Point(points[i][0], points[i][1]), hint);
            v->info() = int32_t(i);
            hint = v->face();
        }
    } else {
        std::vector<std::pair<DT::Point, int32_t>> input;
        input.reserve(points.size());
        for (size_t i = 0; i < points.size(); ++i)
            input.push_back({DT::Point(points[i][0], points[i][1]), int32_t(i)});
        dt.insert(input.begin(), input.end());
    }
    if (dt.dimension() < 2 || dt.number_of_vertices() != points.size()) return false;
    mesh.tris.reserve(dt.number_of_faces());
    for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
        f->info() = int32_t(mesh.tris.size());
        mesh.tris.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
    }
    // nbr[t][i] is across the edge opposite corner i, as CGAL's neighbor(i);
    // vtri[v] the last triangle holding v, as build_adjacency() sets it.
    mesh.nbr.resize(mesh.tris.size());
    mesh.vtri.assign(points.size(), -1);
    for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
        const int32_t t = f->info();
        for (int i = 0; i < 3; ++i) {
            const auto n = f->neighbor(i);
            mesh.nbr[size_t(t)][size_t(i)] = dt.is_infinite(n) ? -1 : n->info();
            mesh.vtri[size_t(f->vertex(i)->info())] = std::max(mesh.vtri[size_t(f->vertex(i)->info())], t);
        }
    }
    return true;
}

bool delaunay_triangulate(const std::vector<Point>& points, TriMesh& mesh) {
    if (!cgal_delaunay_triangulate(points, mesh)) return false;
    lawson_to_delaunay(mesh);
    return true;
}

bool is_locally_delaunay(const TriMesh& mesh, int t, int i) {
    int u = mesh.nbr[t][i];
    if (u < 0) return true;
    const auto& T = mesh.tris[t];
    int j = 0;
    while (j < 3 && mesh.nbr[u][j] != t) ++j;
    int a = T[0], b = T[1], c = T[2], d = mesh.tris[u][j];
    const auto& V = mesh.vertices;
    return !incircle_perturbed(V[a], a, V[b], b, V[c], c, V[d], d);
}

size_t lawson_to_delaunay(TriMesh& mesh, std::vector<std::array<int32_t, 2>>* flipped) {
    // Edge stack; an edge is re-examined whenever a flip changes its quad.
    // It starts with the edges that fail the test (each seen from its
    // lower-numbered triangle): after CGAL only cocircular ties can.
    std::vector<std::pair<int32_t, int32_t>> stack;
    for (size_t t = 0; t < mesh.tris.size(); ++t)
        for (int i = 0; i < 3; ++i)
            if (mesh.nbr[t][size_t(i)] > int32_t(t) && !is_locally_delaunay(mesh, int(t), i))
                stack.push_back({int32_t(t), int32_t(i)});
    size_t flips = 0;
    while (!stack.empty()) {
        auto [t, i] = stack.back();
        stack.pop_back();
        if (is_locally_delaunay(mesh, t, i) || !mesh.can_flip(t, i)) continue;
        int u = mesh.nbr[t][i];
        mesh.flip(t, i);
        ++flips;
        if (flipped) flipped->push_back({mesh.tris[t][0], mesh.tris[t][2]});  // new diagonal (a, d)
        for (int k = 0; k < 3; ++k) {
            stack.push_back({t, k});
            stack.push_back({u, k});
        }
    }
    return flips;
}

}  // namespace gtri
