#include "common/constrained_delaunay.h"

// As delaunay.cpp: CGAL's blocks come from a CgalArena when one is alive
// (none is, here), the same allocator in every file that includes CGAL.
#include "common/cgal_arena.h"
#define CGAL_ALLOCATOR(T) gtri::CgalArenaAllocator<T>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <exception>

namespace gtri {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int32_t, Kernel>;
using Fb = CGAL::Constrained_triangulation_face_base_2<Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
// Crossing constraints would need intersection points CGAL constructs in
// floating point: refused instead (CGAL throws).
using Itag = CGAL::No_constraint_intersection_requiring_constructions_tag;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, Itag>;
}  // namespace

bool constrained_delaunay_triangulate(const std::vector<Point>& points,
                                      const std::vector<std::array<int32_t, 2>>& segments, TriMesh& mesh,
                                      std::vector<std::array<int32_t, 2>>* constrained) {
    mesh = TriMesh();
    mesh.vertices = points;
    if (points.size() < 3) return false;
    try {
        CDT cdt;
        std::vector<CDT::Vertex_handle> handle(points.size());
        CDT::Face_handle hint;
        for (size_t i = 0; i < points.size(); ++i) {
            handle[i] = cdt.insert(CDT::Point(points[i][0], points[i][1]), hint);
            handle[i]->info() = int32_t(i);
            hint = handle[i]->face();
        }
        if (cdt.dimension() < 2 || cdt.number_of_vertices() != points.size()) return false;
        for (const auto& s : segments) {
            if (s[0] < 0 || s[1] < 0 || size_t(s[0]) >= points.size() || size_t(s[1]) >= points.size() || s[0] == s[1])
                return false;
            cdt.insert_constraint(handle[size_t(s[0])], handle[size_t(s[1])]);
        }
        // (A segment through a point is split there by CGAL, no new vertex.)
        if (cdt.number_of_vertices() != points.size()) return false;
        for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
            mesh.tris.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
        if (constrained) {
            constrained->clear();
            for (auto e = cdt.finite_edges_begin(); e != cdt.finite_edges_end(); ++e)
                if (cdt.is_constrained(*e)) {
                    const auto f = e->first;
                    constrained->push_back({f->vertex(CDT::cw(e->second))->info(), f->vertex(CDT::ccw(e->second))->info()});
                }
        }
    } catch (const std::exception&) {
        return false;  // CGAL's refusal of an intersection
    }
    return mesh.build_adjacency();
}

}  // namespace gtri
