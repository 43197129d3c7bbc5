#include "enc/greedy_sampling.h"

#include <algorithm>

#include "common/constrained_delaunay.h"
#include "common/delaunay.h"
#include "common/morton.h"
#include "format/position_coder.h"
#include "common/position_grid.h"
#include "common/raster.h"
#include "enc/sharp_edges.h"
#include "enc/spline_fit.h"

namespace gtri {

namespace {
// Growth per round: fewer rounds (speed) against a finer order; 0.1 rather
// than 0.25 gains on the geometric images for about 11 % more time.
constexpr double kGrowth = 0.1;
// A pixel whose squared error (summed over channels) is below this is fitted
// exactly for every output type: (2^-17)^2, half a 16-bit quantum. Constant
// and piecewise-linear regions get no vertices past this point.
constexpr double kNegligibleError = 1.0 / (double(1 << 17) * double(1 << 17));
}  // namespace

std::vector<int32_t> error_driven_sampling(const PlaneMoments& moments, const std::vector<int32_t>& initial,
                                           int count, double edge_threshold, int threads, int shift,
                                           const std::vector<std::array<int32_t, 2>>* constraints) {
    const std::vector<const float*>& planes = moments.planes();
    const int w = moments.width(), h = moments.height();
    const size_t n = size_t(w) * size_t(h);
    const PositionGrid grid(w, h, shift);
    count = int(std::min<int64_t>(count, int64_t(grid.coarse_w()) * grid.coarse_h()));
    std::vector<int32_t> order;
    std::vector<char> is_vertex(n, 0);
    std::vector<int32_t> slot(constraints && !constraints->empty() ? n : 0, -1);  // pixel -> vertex (constraints)
    for (int32_t p : initial) {
        p = grid.nearest(p);
        if (!is_vertex[size_t(p)] && int(order.size()) < count) {
            is_vertex[size_t(p)] = 1;
            order.push_back(p);
        }
    }
    // The free lattice point for a new vertex at `pixel` (or pulled to
    // `pulled`): the nearest to either, else one of the lattice points
    // around (-1: all taken).
    auto free_lattice_point = [&](int32_t pixel, int32_t pulled) {
        for (int32_t q : {grid.nearest(pulled), grid.nearest(pixel)})
            if (!is_vertex[size_t(q)]) return q;
        const int px = pixel % w, py = pixel / w, s = grid.step();
        for (int dy = -s; dy <= s; dy += s)
            for (int dx = -s; dx <= s; dx += s) {
                const int32_t q = grid.nearest(std::clamp(py + dy, 0, h - 1) * w + std::clamp(px + dx, 0, w - 1));
                if (!is_vertex[size_t(q)]) return q;
            }
        return int32_t(-1);
    };
    const size_t nc = planes.size();
    // Squared gradient (central differences, summed over channels), for snapping.
    std::vector<float> grad;
    if (edge_threshold > 0) {
        grad.assign(n, 0.0f);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                double g = 0;
                for (size_t c = 0; c < nc; ++c) {
                    const float* P = planes[c];
                    const double gx = P[size_t(y) * w + std::min(x + 1, w - 1)] - P[size_t(y) * w + std::max(x - 1, 0)];
                    const double gy = P[size_t(std::min(y + 1, h - 1)) * w + x] - P[size_t(std::max(y - 1, 0)) * w + x];
                    g += gx * gx + gy * gy;
                }
                grad[size_t(y) * w + x] = float(g);
            }
    }
    auto snap = [&](int32_t p) {
        if (grad.empty()) return p;
        const int px = p % w, py = p / w;
        int32_t best = p;
        float best_g = grad[size_t(p)];
        for (int dy = -2; dy <= 2; ++dy)
            for (int dx = -2; dx <= 2; ++dx) {
                const int x = px + dx, y = py + dy;
                if (x < 0 || y < 0 || x >= w || y >= h || dx * dx + dy * dy > 5) continue;
                const int32_t q = int32_t(y) * w + x;
                if (grad[size_t(q)] > best_g * 1.0001f && !is_vertex[size_t(q)]) {
                    best_g = grad[size_t(q)];
                    best = q;
                }
            }
        // Only a real step pulls: a gradient of at least the sharp threshold.
        return best_g >= float(edge_threshold * edge_threshold) ? best : p;
    };
    bool canonical = false;
    while (int(order.size()) < count) {
        std::vector<Point> pts(order.size());
        for (size_t i = 0; i < order.size(); ++i) pts[i] = {order[i] % w, order[i] / w};
        // Once the fit is exact, check it on the file's triangulation: the
        // pixel grid is full of co-circular points, whose Delaunay
        // triangulation depends on the insertion order, and the file's is the
        // canonical order's. (Only then: the insertion order's meshes sample
        // better while there is error left.)
        TriMesh mesh;
        if (constraints && !constraints->empty()) {
            // The segments both of whose ends are vertices, by the vertices'
            // order (the canonical one once the fit is exact).
            std::vector<int32_t> at(order.size());
            for (size_t i = 0; i < at.size(); ++i) at[i] = int32_t(i);
            if (canonical)
                std::sort(at.begin(), at.end(),
                          [&](int32_t a, int32_t b) { return morton_key(pts[size_t(a)]) < morton_key(pts[size_t(b)]); });
            std::vector<Point> sorted(pts.size());
            for (size_t i = 0; i < at.size(); ++i) {
                sorted[i] = pts[size_t(at[i])];
                slot[size_t(order[size_t(at[i])])] = int32_t(i);
            }
            pts.swap(sorted);
            std::vector<std::array<int32_t, 2>> segments;
            for (const auto& c : *constraints)
                if (slot[size_t(c[0])] >= 0 && slot[size_t(c[1])] >= 0)
                    segments.push_back({slot[size_t(c[0])], slot[size_t(c[1])]});
            if (!constrained_delaunay_triangulate(pts, segments, mesh) && !delaunay_triangulate(pts, mesh)) break;
        } else {
            if (canonical) sort_canonical(pts);
            if (!delaunay_triangulate(pts, mesh)) break;
        }
        std::vector<std::vector<double>> coef;
        const Wedges wedges = build_wedges(mesh, edge_threshold > 0
                                                     ? choose_sharp_edges(mesh, moments, edge_threshold, threads)
                                                     : std::vector<uint8_t>());
        SplineSums sums = spline_sums(mesh, moments, threads, true);
        if (!fit_spline(mesh, wedges, sums, w, h, planes, coef)) break;
        // Per triangle its squared error, from the fit's sums; the worst
        // pixel only of the triangles visited below (a tenth or so).
        std::vector<double> sse(mesh.tris.size());
        for (size_t t = 0; t < sse.size(); ++t) sse[t] = triangle_sse(sums, t, wedges.corner[t], coef);
        std::vector<int32_t> rank(mesh.tris.size());
        for (size_t t = 0; t < rank.size(); ++t) rank[t] = int32_t(t);
        std::sort(rank.begin(), rank.end(), [&](int32_t a, int32_t b) {
            return sse[size_t(a)] > sse[size_t(b)] || (sse[size_t(a)] == sse[size_t(b)] && a < b);
        });
        // Vertices added this round are marked 2: a triangle's worst pixel
        // is sought among the pixels that were not vertices when it was fitted.
        auto worst_pixel = [&](int32_t t, double& max) {
            const auto& T = wedges.corner[size_t(t)];
            int32_t pixel = -1;
            max = -1;
            raster_triangle(mesh, int(t), w, [&](size_t p, double b0, double b1, double b2) {
                double e = 0;
                for (size_t c = 0; c < nc; ++c) {
                    const auto& a = coef[c];
                    double d = planes[c][p] - (b0 * a[size_t(T[0])] + b1 * a[size_t(T[1])] + b2 * a[size_t(T[2])]);
                    e += d * d;
                }
                if (e > max && is_vertex[p] != 1) {
                    max = e;
                    pixel = int32_t(p);
                }
            });
            return pixel;
        };
        const size_t round_start = order.size();
        const int want = std::max(4, int(double(order.size()) * kGrowth));
        int added = 0;
        for (int32_t t : rank) {
            if (added >= want || int(order.size()) >= count) break;
            double max = 0;
            const int32_t pixel = worst_pixel(t, max);
            if (pixel < 0 || max <= kNegligibleError * double(nc) || is_vertex[size_t(pixel)]) continue;
            // (If the step is taken there already, the pixel itself.)
            const int32_t at = free_lattice_point(pixel, snap(pixel));
            if (at < 0) continue;
            is_vertex[size_t(at)] = 2;
            order.push_back(at);
            ++added;
        }
        for (size_t i = round_start; i < order.size(); ++i) is_vertex[size_t(order[i])] = 1;
        if (added == 0) {
            if (canonical) break;  // the fit is exact everywhere
            canonical = true;
        }
    }
    return order;
}

}  // namespace gtri
