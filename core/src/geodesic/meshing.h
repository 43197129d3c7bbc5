// Farthest point meshing (paper §3.2): the anisotropic Delaunay triangulation
// as the dual of the geodesic Voronoi diagram, kept a valid triangulation of
// the image rectangle.
//
// Sampling: farthest points, corners first; a point whose Voronoi cell would
// touch the image border is replaced by the split point of the border edge it
// encroaches (the border pixel of its cell nearest to it). Dual: a 2x2 pixel
// window holding 3 labels is a Voronoi vertex and gives a triangle, 4 labels
// give two. Repairs: isolated vertices, inverted or flat triangles and other
// defects insert the points the paper names (a Voronoi vertex, the nearest
// point of a shared cell boundary), through the same border rule, until the
// dual is valid or a bound is hit; then the Euclidean Delaunay triangulation
// of the same vertices, flipped towards the dual's edges where a single flip
// brings one in, is used instead (counted as a fallback).
#pragma once
#include <cstdint>
#include <vector>

#include "geodesic/fast_marching.h"
#include "common/mesh.h"
#include "common/position_grid.h"

namespace gtri {

struct MeshingResult {
    TriMesh mesh;           // vertices in insertion order (samples, then repairs)
    int samples = 0;        // vertices from the sampling
    int repairs = 0;        // vertices added by repairs
    bool fallback = false;  // the dual never became valid: Delaunay flipped towards it
    int recovered_edges = 0;  // dual edges the fallback brought in by flips
};

class FarthestPointMesher {
public:
    explicit FarthestPointMesher(const MetricField& metric);
    // Takes the metric and frees it once the engine is built.
    explicit FarthestPointMesher(MetricField&& metric);

    // Every vertex from now on on the position lattice of `shift`
    // (position_grid.h): the farthest points are sought among its points,
    // and the initial, border and repair points go to the nearest of them.
    void set_lattice(int shift) { lattice_ = PositionGrid(w_, h_, shift); }

    // Farthest point sampling with the border rule, up to `count` samples.
    // `initial`: points inserted (with the border rule) right after the
    // image corners, before the farthest points proper.
    void sample(int count, const std::vector<int32_t>& initial = {});
    const std::vector<int32_t>& samples() const { return order_; }

    // Geodesic mesh on the first m samples (m <= samples().size()), repaired
    // (adding vertices) when allowed.
    MeshingResult mesh(int m, bool repairs_allowed = true);
    // A geodesic mesh with exactly n vertices (n <= samples().size()).
    MeshingResult mesh_exact(int n);

    // The geodesic Voronoi dual of the engine's current labels (no repairs).
    // Exposed for tests. `bad_points` receives the repair points it asks for.
    bool dual(const std::vector<int32_t>& seeds, TriMesh& out, std::vector<int32_t>& bad_points);

private:
    // Inserts p, or the split point if p's cell touches the border. Returns
    // the pixel actually inserted.
    int32_t insert_with_border_rule(int32_t p, int32_t label);

    int w_, h_;
    PositionGrid lattice_;
    GeodesicEngine engine_;
    std::vector<int32_t> order_;
    std::vector<int32_t> touched_;  // pixels whose distance changed (for the max tracker)
};

}  // namespace gtri
