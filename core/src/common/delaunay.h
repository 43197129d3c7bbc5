// Euclidean Delaunay triangulation of integer points, made unique: CGAL builds
// it (exact predicates), then Lawson flips with the perturbed in-circle test of
// geometry.h settle every cocircular tie the same way on every machine.
#pragma once
#include <memory>
#include <thread>
#include <vector>

#include "common/mesh.h"

namespace gtri {

// Triangulates `points` (indices = positions in the vector). Returns false if
// the points are all collinear or fewer than 3.
bool delaunay_triangulate(const std::vector<Point>& points, TriMesh& mesh);
// Its first stage: CGAL's triangulation, with the adjacency build_adjacency()
// would give its triangles (read off CGAL's), before the canonical flips.
bool cgal_delaunay_triangulate(const std::vector<Point>& points, TriMesh& mesh);

// delaunay_triangulate of points while a decoder is still producing them,
// on a thread of its own: publish() them as they become final (in order;
// `points` must not move meanwhile), then finish() with all of them. The
// same mesh as delaunay_triangulate(points), found while the stream is read
// (4096² decode: the positions took 0.04 s, CGAL 0.07 s after them).
class StreamingDelaunay {
public:
    explicit StreamingDelaunay(size_t count);  // starts the thread
    ~StreamingDelaunay();                      // without finish(): stops it
    StreamingDelaunay(const StreamingDelaunay&) = delete;
    StreamingDelaunay& operator=(const StreamingDelaunay&) = delete;

    void publish(const Point* points, size_t n);  // points[0 .. n) are final
    // Waits for the thread. false as delaunay_triangulate's (or not `count`
    // points); the thread's exceptions (bad_alloc) are rethrown here.
    bool finish(const std::vector<Point>& points, TriMesh& mesh);

private:
    struct Shared;
    void run();
    size_t count_;
    std::unique_ptr<Shared> shared_;
    TriMesh mesh_;  // the thread's, until finish()
    std::thread thread_;
};

// Is edge (t, i) locally Delaunay under the perturbed predicate?
bool is_locally_delaunay(const TriMesh& mesh, int t, int i);

// Lawson flips until every edge is locally Delaunay. If `flipped` is given,
// each flip's new edge (as a vertex pair) is appended in order. Returns the
// number of flips.
size_t lawson_to_delaunay(TriMesh& mesh, std::vector<std::array<int32_t, 2>>* flipped = nullptr);

}  // namespace gtri
