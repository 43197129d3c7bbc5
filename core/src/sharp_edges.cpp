#include "sharp_edges.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "raster.h"
#include "wedges.h"

namespace gtri {

namespace {

// f(x, y) = c0 + c1 (x - cx) + c2 (y - cy), per channel.
struct LocalFit {
    bool valid = false;
    double cx = 0, cy = 0;
    std::vector<std::array<double, 3>> c;
    double at(size_t ch, const Point& p) const { return c[ch][0] + c[ch][1] * (p[0] - cx) + c[ch][2] * (p[1] - cy); }
};

LocalFit fit_triangle(const TriMesh& m, int t, int w, const std::vector<const float*>& planes) {
    LocalFit f;
    const auto& T = m.tris[size_t(t)];
    for (int k = 0; k < 3; ++k) {
        f.cx += m.vertices[size_t(T[k])][0] / 3.0;
        f.cy += m.vertices[size_t(T[k])][1] / 3.0;
    }
    const size_t nc = planes.size();
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3, Eigen::Index(nc));
    int n = 0;
    auto add = [&](size_t p) {
        const double x = double(p % size_t(w)) - f.cx, y = double(p / size_t(w)) - f.cy;
        const Eigen::Vector3d r(1.0, x, y);
        A += r * r.transpose();
        for (size_t c = 0; c < nc; ++c) B.col(Eigen::Index(c)) += r * double(planes[c][p]);
        ++n;
    };
    raster_triangle(m, t, w, [&](size_t p, double, double, double) { add(p); });
    for (int k = 0; k < 3; ++k) add(size_t(m.vertices[size_t(T[k])][1]) * size_t(w) + size_t(m.vertices[size_t(T[k])][0]));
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

std::vector<uint8_t> choose_sharp_edges(const TriMesh& m, int w, const std::vector<const float*>& planes,
                                        double threshold, int threads) {
    const std::vector<Edge> edges = interior_edges(m);
    std::vector<uint8_t> sharp(edges.size(), 0);
    std::vector<LocalFit> fits(m.tris.size());
    for_each_triangle_run(m, threads, [&](size_t first, size_t last) {
        for (size_t t = first; t < last; ++t) fits[t] = fit_triangle(m, int(t), w, planes);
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
        for (size_t c = 0; c < planes.size(); ++c) {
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
