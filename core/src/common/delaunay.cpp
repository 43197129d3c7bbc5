#include "common/delaunay.h"

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>

// Before any CGAL header: CGAL's blocks come from a CgalArena when one is alive.
#include "common/cgal_arena.h"
#define CGAL_ALLOCATOR(T) gtri::CgalArenaAllocator<T>

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include "common/morton.h"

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

namespace {
// About two faces a vertex. Below 4 MiB (the huge-page threshold) the arena
// would only add a large zeroed chunk to every small triangulation.
std::unique_ptr<CgalArena> arena_for(size_t points) {
    const size_t expected = (2 * points + 64) * sizeof(Tds::Face) + (points + 64) * sizeof(Tds::Vertex);
    if (expected < (size_t(4) << 20)) return nullptr;
    return std::make_unique<CgalArena>(expected + expected / 16);
}

bool in_morton_order(const Point* points, size_t first, size_t last) {
    for (size_t i = std::max<size_t>(first, 1); i < last; ++i)
        if (!(morton_key(points[i - 1]) < morton_key(points[i]))) return false;
    return true;
}

// The codec's canonical order is spatially coherent already: each point is
// located from the last one's face, without CGAL's spatial sort and its copy
// of the input (a sixth of the stage at 4096²).
void insert_in_order(DT& dt, const Point* points, size_t first, size_t last, DT::Face_handle& hint) {
    for (size_t i = first; i < last; ++i) {
        const DT::Vertex_handle v = dt.insert(DT::Point(points[i][0], points[i][1]), hint);
        v->info() = int32_t(i);
        hint = v->face();
    }
}

// The triangles of `dt` (its `count` vertices numbered by their info()), with
// the adjacency build_adjacency() would give them, read off CGAL's.
bool extract(DT& dt, size_t count, TriMesh& mesh) {
    mesh.tris.clear();
    if (dt.dimension() < 2 || dt.number_of_vertices() != count) return false;
    mesh.tris.reserve(dt.number_of_faces());
    for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
        f->info() = int32_t(mesh.tris.size());
        mesh.tris.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
    }
    // nbr[t][i] is across the edge opposite corner i, as CGAL's neighbor(i);
    // vtri[v] the last triangle holding v, as build_adjacency() sets it.
    mesh.nbr.resize(mesh.tris.size());
    mesh.vtri.assign(count, -1);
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
}  // namespace

bool cgal_delaunay_triangulate(const std::vector<Point>& points, TriMesh& mesh) {
    mesh.vertices = points;
    mesh.tris.clear();
    if (points.size() < 3) return false;
    const std::unique_ptr<CgalArena> arena = arena_for(points.size());
    DT dt;
    if (in_morton_order(points.data(), 0, points.size())) {
        DT::Face_handle hint;
        insert_in_order(dt, points.data(), 0, points.size(), hint);
    } else {
        std::vector<std::pair<DT::Point, int32_t>> input;
        input.reserve(points.size());
        for (size_t i = 0; i < points.size(); ++i)
            input.push_back({DT::Point(points[i][0], points[i][1]), int32_t(i)});
        dt.insert(input.begin(), input.end());
    }
    return extract(dt, points.size(), mesh);
}

struct StreamingDelaunay::Shared {
    std::mutex m;
    std::condition_variable cv;
    const Point* points = nullptr;
    size_t ready = 0;      // points[0 .. ready) are final
    bool closed = false;   // no more will come (finish or abandon)
    bool abandoned = false;
    // The thread's results.
    bool in_order = true;  // false: it stopped at a point out of Morton order
    bool ok = false;
    std::exception_ptr error;
};

StreamingDelaunay::StreamingDelaunay(size_t count) : count_(count), shared_(std::make_unique<Shared>()) {
    thread_ = std::thread([this] { run(); });
}

StreamingDelaunay::~StreamingDelaunay() {
    if (!thread_.joinable()) return;
    {
        std::lock_guard<std::mutex> lock(shared_->m);
        shared_->closed = shared_->abandoned = true;
    }
    shared_->cv.notify_one();
    thread_.join();
}

void StreamingDelaunay::publish(const Point* points, size_t n) {
    {
        std::lock_guard<std::mutex> lock(shared_->m);
        shared_->points = points;
        shared_->ready = std::min(n, count_);
    }
    shared_->cv.notify_one();
}

void StreamingDelaunay::run() {
    Shared& sh = *shared_;
    try {
        // The arena is this thread's, and the triangulation ends inside it.
        // (Its first chunk for at most 2^17 points: the count is the file's
        // claim until the positions are decoded; later chunks come as needed.)
        const std::unique_ptr<CgalArena> arena = arena_for(std::min(count_, size_t(1) << 17));
        DT dt;
        DT::Face_handle hint;
        size_t done = 0;
        for (;;) {
            const Point* points;
            size_t ready;
            {
                std::unique_lock<std::mutex> lock(sh.m);
                sh.cv.wait(lock, [&] { return sh.ready > done || sh.closed; });
                if (sh.abandoned) return;
                points = sh.points;
                ready = sh.ready;
                if (ready <= done && sh.closed) break;
            }
            // Not in the canonical order (the position decoder gives no
            // other, but the triangulation must not depend on it): the
            // other path of delaunay_triangulate, left to finish().
            if (!in_morton_order(points, done, ready)) {
                sh.in_order = false;
                return;
            }
            insert_in_order(dt, points, done, ready, hint);
            done = ready;
        }
        sh.ok = done == count_ && count_ >= 3 && extract(dt, count_, mesh_);
    } catch (...) {
        sh.error = std::current_exception();
    }
}

bool StreamingDelaunay::finish(const std::vector<Point>& points, TriMesh& mesh) {
    if (points.size() != count_) return false;
    publish(points.data(), points.size());
    {
        std::lock_guard<std::mutex> lock(shared_->m);
        shared_->closed = true;
    }
    shared_->cv.notify_one();
    thread_.join();
    if (shared_->error) std::rethrow_exception(shared_->error);
    if (!shared_->in_order) return delaunay_triangulate(points, mesh);
    if (!shared_->ok) return false;
    mesh = std::move(mesh_);
    mesh.vertices = points;
    lawson_to_delaunay(mesh);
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
