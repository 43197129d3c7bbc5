#include "enc/edge_optimizer.h"

#include <algorithm>
#include <array>
#include <cstdint>

#include "enc/plane_moments.h"
#include "common/raster.h"

namespace gtri {

namespace {
// A flip must remove a quarter of the quadrilateral's error: smaller gains
// do not pay for the flip's bits (measured on camera, phantom, pic5, pic6).
constexpr double kMinGain = 0.75;
// Squared error of the linear interpolant on triangle (a, b, c) against the
// pixels it covers (all edges inclusive: a shared edge counts in both
// triangles of either configuration alike, so comparisons stay fair). Along a
// row the interpolant is affine in x: a row costs one closed form a channel.
double triangle_sse(const TriMesh& m, int32_t a, int32_t b, int32_t c, const PlaneMoments& moments,
                    const std::vector<std::vector<double>>& values) {
    const Point& A = m.vertices[size_t(a)];
    const Point& B = m.vertices[size_t(b)];
    const Point& C = m.vertices[size_t(c)];
    const int64_t area2 = orient(A, B, C);
    if (area2 <= 0) return 1e300;
    const double inv = 1.0 / double(area2);
    const detail::EdgeFunction E[3] = {detail::edge_function(B, C), detail::edge_function(C, A),
                                       detail::edge_function(A, B)};
    const bool inclusive[3] = {true, true, true};
    double sse = 0;
    for (size_t ch = 0; ch < moments.channels(); ++ch) {
        const auto& v = values[ch];
        const double va = v[size_t(a)], vb = v[size_t(b)], vc = v[size_t(c)];
        const detail::AffineInterpolant g = detail::affine_interpolant(E, va, vb, vc, inv);
        triangle_spans(A, B, C, inclusive, [&](int y, int lo, int hi) {
            const int n = hi - lo + 1;
            sse += run_affine_sse(moments.run(ch, y, lo, n), double(n), g.g0 + g.gy * y + g.gx * lo, g.gx);
        });
    }
    // (Rounding of the closed forms can leave a hair below zero.)
    return std::max(sse, 0.0);
}
}  // namespace

size_t optimize_edges_for_fit(TriMesh& mesh, const PlaneMoments& moments,
                              const std::vector<std::vector<double>>& values, int passes,
                              const LockedEdges* locked) {
    size_t flips = 0;
    // SSE of each current triangle, computed on first use; a flip rewrites
    // its two triangles and forgets theirs.
    std::vector<double> cached(mesh.tris.size(), -1.0);
    auto current_sse = [&](int t) {
        if (cached[size_t(t)] < 0) {
            const auto& T = mesh.tris[size_t(t)];
            cached[size_t(t)] = triangle_sse(mesh, T[0], T[1], T[2], moments, values);
        }
        return cached[size_t(t)];
    };
    // A later pass decides an edge as before unless one of its triangles
    // changed since: only those edges are looked at again (the same flips).
    uint64_t clock = 0;
    std::vector<uint64_t> changed(mesh.tris.size(), 0);                    // clock of a triangle's last flip
    std::vector<std::array<uint64_t, 3>> checked(mesh.tris.size(), {0, 0, 0});  // clock of an edge's last test
    for (int pass = 0; pass < passes; ++pass) {
        size_t made = 0;
        for (size_t t = 0; t < mesh.tris.size(); ++t)
            for (int i = 0; i < 3; ++i) {
                const int u = mesh.nbr[t][size_t(i)];
                if (u < 0 || size_t(u) < t) continue;
                uint64_t& seen = checked[t][size_t(i)];
                if (seen > 0 && changed[t] < seen && changed[size_t(u)] < seen) continue;
                seen = ++clock;
                if (!mesh.can_flip(int(t), i)) continue;
                const auto T = mesh.tris[t];
                const int32_t a = T[size_t(i)], b = T[size_t((i + 1) % 3)], c = T[size_t((i + 2) % 3)];
                if (locked && locked->contains(mesh.vertices[size_t(b)], mesh.vertices[size_t(c)])) continue;
                int j = 0;
                while (mesh.nbr[size_t(u)][size_t(j)] != int(t)) ++j;
                const int32_t d = mesh.tris[size_t(u)][size_t(j)];
                // Now: (a, b, c) + (d, c, b); flipped: (a, b, d) + (a, d, c).
                const double now = current_sse(int(t)) + current_sse(u);
                const double flipped = triangle_sse(mesh, a, b, d, moments, values) +
                                       triangle_sse(mesh, a, d, c, moments, values);
                if (flipped < now * kMinGain) {
                    mesh.flip(int(t), i);
                    cached[t] = cached[size_t(u)] = -1.0;
                    changed[t] = changed[size_t(u)] = clock;
                    ++made;
                }
            }
        flips += made;
        if (made == 0) break;
    }
    return flips;
}

}  // namespace gtri
