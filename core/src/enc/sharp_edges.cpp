#include "enc/sharp_edges.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "enc/plane_moments.h"
#include "common/raster.h"
#include "format/wedges.h"

namespace gtri {

namespace {

// f(x, y) = c0 + c1 (x - cx) + c2 (y - cy), per channel.
struct LocalFit {
    bool valid = false;
    double cx = 0, cy = 0;
    std::vector<std::array<double, 3>> c;
    double at(size_t ch, const Point& p) const { return c[ch][0] + c[ch][1] * (p[0] - cx) + c[ch][2] * (p[1] - cy); }
};

LocalFit fit_triangle(const TriMesh& m, int t, const PlaneMoments& moments) {
    LocalFit f;
    const auto& T = m.tris[size_t(t)];
    for (int k = 0; k < 3; ++k) {
        f.cx += m.vertices[size_t(T[k])][0] / 3.0;
        f.cy += m.vertices[size_t(T[k])][1] / 3.0;
    }
    const size_t nc = moments.channels();
    const int w = moments.width();
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3, Eigen::Index(nc));
    int n = 0;
    // Pixels x0 .. x0 + len - 1 of row y: with X = x - cx = u0 + k and
    // Y = y - cy, the sums of r r^T and r f, r = (1, X, Y), in closed form.
    auto add_run = [&](int y, int x0, int len) {
        const double N = double(len), K1 = run_k1(N), K2 = run_k2(N);
        const double u0 = double(x0) - f.cx, Y = double(y) - f.cy;
        const double sx = u0 * N + K1, sxx = u0 * u0 * N + 2.0 * u0 * K1 + K2;
        A(0, 0) += N;
        A(0, 1) += sx;
        A(0, 2) += Y * N;
        A(1, 1) += sxx;
        A(1, 2) += Y * sx;
        A(2, 2) += Y * Y * N;
        for (size_t c = 0; c < nc; ++c) {
            const PlaneMoments::Run r = moments.run(c, y, x0, len);
            B(0, Eigen::Index(c)) += r.f;
            B(1, Eigen::Index(c)) += u0 * r.f + r.kf;
            B(2, Eigen::Index(c)) += Y * r.f;
        }
        n += len;
    };
    raster_triangle_runs(m, t, w, [&](size_t p, int len, double, double, double, double, double) {
        const size_t y = p / size_t(w);
        add_run(int(y), int(p - y * size_t(w)), len);
    });
    for (int k = 0; k < 3; ++k) add_run(m.vertices[size_t(T[k])][1], m.vertices[size_t(T[k])][0], 1);
    A(1, 0) = A(0, 1);
    A(2, 0) = A(0, 2);
    A(2, 1) = A(1, 2);
    if (n < 6) return f;  // too few pixels to tell a jump from noise
    // A touch of ridge on the slopes for needle-thin triangles.
    A(1, 1) += 1e-3;
    A(2, 2) += 1e-3;
    Eigen::MatrixXd X = A.ldlt().solve(B);
    f.c.resize(nc);
    for (size_t c = 0; c < nc; ++c)
        for (int j = 0; j < 3; ++j) f.c[c][size_t(j)] = X(j, Eigen::Index(c));
    f.valid = true;
    return f;
}

}  // namespace

std::vector<uint8_t> choose_sharp_edges(const TriMesh& m, const PlaneMoments& moments, double threshold,
                                        int threads) {
    const std::vector<Edge> edges = interior_edges(m);
    std::vector<uint8_t> sharp(edges.size(), 0);
    std::vector<LocalFit> fits(m.tris.size());
    for_each_triangle_run(m, threads, [&](size_t first, size_t last) {
        for (size_t t = first; t < last; ++t) fits[t] = fit_triangle(m, int(t), moments);
    });
    const double limit2 = threshold * threshold;
    for (size_t e = 0; e < edges.size(); ++e) {
        int t, i;
        if (!m.find_edge(edges[e][0], edges[e][1], t, i)) continue;
        const int u = m.nbr[size_t(t)][size_t(i)];
        if (u < 0 || !fits[size_t(t)].valid || !fits[size_t(u)].valid) continue;
        const Point& a = m.vertices[size_t(edges[e][0])];
        const Point& b = m.vertices[size_t(edges[e][1])];
        double j2 = 0;
        for (size_t c = 0; c < moments.channels(); ++c) {
            const double da = fits[size_t(t)].at(c, a) - fits[size_t(u)].at(c, a);
            const double db = fits[size_t(t)].at(c, b) - fits[size_t(u)].at(c, b);
            j2 += (da * da + da * db + db * db) / 3.0;  // mean square of the linear gap along the edge
        }
        if (j2 > limit2) sharp[e] = 1;
    }
    // Drop sharp edges that split nothing: both ends inside the image with no
    // other sharp edge. Removing one can orphan a neighbour: repeat.
    std::vector<uint8_t> on_border(m.vertices.size(), 0);
    for (size_t t = 0; t < m.tris.size(); ++t)
        for (int i = 0; i < 3; ++i)
            if (m.nbr[t][size_t(i)] < 0) {
                on_border[size_t(m.tris[t][(i + 1) % 3])] = 1;
                on_border[size_t(m.tris[t][(i + 2) % 3])] = 1;
            }
    for (bool changed = true; changed;) {
        changed = false;
        std::vector<int> degree(m.vertices.size(), 0);
        for (size_t e = 0; e < edges.size(); ++e)
            if (sharp[e]) {
                ++degree[size_t(edges[e][0])];
                ++degree[size_t(edges[e][1])];
            }
        for (size_t e = 0; e < edges.size(); ++e) {
            if (!sharp[e]) continue;
            const int32_t a = edges[e][0], b = edges[e][1];
            const bool a_idle = !on_border[size_t(a)] && degree[size_t(a)] == 1;
            const bool b_idle = !on_border[size_t(b)] && degree[size_t(b)] == 1;
            if (a_idle && b_idle) {
                sharp[e] = 0;
                changed = true;
            }
        }
    }
    return sharp;
}

}  // namespace gtri
