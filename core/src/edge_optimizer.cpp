#include "edge_optimizer.h"

#include <algorithm>

namespace gtri {

namespace {
// A flip must remove a quarter of the quadrilateral's error: smaller gains
// do not pay for the flip's bits (measured on camera, phantom, pic5, pic6).
constexpr double kMinGain = 0.75;
// Squared error of the linear interpolant on triangle (a, b, c) against the
// pixels it covers (all edges inclusive: a shared edge counts in both
// triangles of either configuration alike, so comparisons stay fair).
double triangle_sse(const TriMesh& m, int32_t a, int32_t b, int32_t c, const std::vector<const float*>& planes,
                    int w, const std::vector<std::vector<double>>& values) {
    const Point& A = m.vertices[size_t(a)];
    const Point& B = m.vertices[size_t(b)];
    const Point& C = m.vertices[size_t(c)];
    const int64_t area2 = orient(A, B, C);
    if (area2 <= 0) return 1e300;
    const double inv = 1.0 / double(area2);
    const int ymin = std::min({A[1], B[1], C[1]}), ymax = std::max({A[1], B[1], C[1]});
    const int xmin = std::min({A[0], B[0], C[0]}), xmax = std::max({A[0], B[0], C[0]});
    double sse = 0;
    for (int y = ymin; y <= ymax; ++y)
        for (int x = xmin; x <= xmax; ++x) {
            const Point p{x, y};
            const int64_t w0 = orient(B, C, p), w1 = orient(C, A, p), w2 = orient(A, B, p);
            if (w0 < 0 || w1 < 0 || w2 < 0) continue;
            const double b0 = double(w0) * inv, b1 = double(w1) * inv, b2 = 1.0 - b0 - b1;
            const size_t i = size_t(y) * size_t(w) + size_t(x);
            for (size_t ch = 0; ch < planes.size(); ++ch) {
                const auto& v = values[ch];
                const double d = planes[ch][i] - (b0 * v[size_t(a)] + b1 * v[size_t(b)] + b2 * v[size_t(c)]);
                sse += d * d;
            }
        }
    return sse;
}
}  // namespace

size_t optimize_edges_for_fit(TriMesh& mesh, const std::vector<const float*>& planes, int w,
                              const std::vector<std::vector<double>>& values, int passes) {
    size_t flips = 0;
    for (int pass = 0; pass < passes; ++pass) {
        size_t made = 0;
        for (size_t t = 0; t < mesh.tris.size(); ++t)
            for (int i = 0; i < 3; ++i) {
                const int u = mesh.nbr[t][size_t(i)];
                if (u < 0 || size_t(u) < t || !mesh.can_flip(int(t), i)) continue;
                const auto T = mesh.tris[t];
                const int32_t a = T[size_t(i)], b = T[size_t((i + 1) % 3)], c = T[size_t((i + 2) % 3)];
                int j = 0;
                while (mesh.nbr[size_t(u)][size_t(j)] != int(t)) ++j;
                const int32_t d = mesh.tris[size_t(u)][size_t(j)];
                // Now: (a, b, c) + (d, c, b); flipped: (a, b, d) + (a, d, c).
                const double now = triangle_sse(mesh, a, b, c, planes, w, values) +
                                   triangle_sse(mesh, d, c, b, planes, w, values);
                const double flipped = triangle_sse(mesh, a, b, d, planes, w, values) +
                                       triangle_sse(mesh, a, d, c, planes, w, values);
                if (flipped < now * kMinGain) {
                    mesh.flip(int(t), i);
                    ++made;
                }
            }
        flips += made;
        if (made == 0) break;
    }
    return flips;
}

}  // namespace gtri
