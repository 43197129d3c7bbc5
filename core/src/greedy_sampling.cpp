#include "greedy_sampling.h"

#include <algorithm>

#include "delaunay.h"
#include "raster.h"
#include "spline_fit.h"

namespace gtri {

namespace {
// Growth per round: fewer rounds (speed) against a finer order.
constexpr double kGrowth = 0.25;
// A pixel whose squared error (summed over channels) is below this is fitted
// exactly for every output type: (2^-17)^2, half a 16-bit quantum. Constant
// and piecewise-linear regions get no vertices past this point.
constexpr double kNegligibleError = 1.0 / (double(1 << 17) * double(1 << 17));
}  // namespace

std::vector<int32_t> error_driven_sampling(const std::vector<const float*>& planes, int w, int h,
                                           const std::vector<int32_t>& initial, int count) {
    const size_t n = size_t(w) * size_t(h);
    count = int(std::min<int64_t>(count, int64_t(n)));
    std::vector<int32_t> order;
    std::vector<char> is_vertex(n, 0);
    for (int32_t p : initial)
        if (!is_vertex[size_t(p)] && int(order.size()) < count) {
            is_vertex[size_t(p)] = 1;
            order.push_back(p);
        }
    const size_t nc = planes.size();
    while (int(order.size()) < count) {
        std::vector<Point> pts(order.size());
        for (size_t i = 0; i < order.size(); ++i) pts[i] = {order[i] % w, order[i] / w};
        TriMesh mesh;
        std::vector<std::vector<double>> coef;
        if (!delaunay_triangulate(pts, mesh) || !fit_spline(mesh, w, h, planes, coef)) break;
        // Per triangle: squared error and its worst pixel.
        struct Worst {
            double sse = 0, max = -1;
            int32_t pixel = -1;
        };
        std::vector<Worst> worst(mesh.tris.size());
        for (size_t t = 0; t < mesh.tris.size(); ++t) {
            const auto& T = mesh.tris[t];
            Worst& W = worst[t];
            raster_triangle(mesh, int(t), w, [&](size_t p, double b0, double b1, double b2) {
                double e = 0;
                for (size_t c = 0; c < nc; ++c) {
                    const auto& a = coef[c];
                    double d = planes[c][p] - (b0 * a[size_t(T[0])] + b1 * a[size_t(T[1])] + b2 * a[size_t(T[2])]);
                    e += d * d;
                }
                W.sse += e;
                if (e > W.max && !is_vertex[p]) {
                    W.max = e;
                    W.pixel = int32_t(p);
                }
            });
        }
        std::vector<int32_t> rank(mesh.tris.size());
        for (size_t t = 0; t < rank.size(); ++t) rank[t] = int32_t(t);
        std::sort(rank.begin(), rank.end(), [&](int32_t a, int32_t b) {
            return worst[size_t(a)].sse > worst[size_t(b)].sse || (worst[size_t(a)].sse == worst[size_t(b)].sse && a < b);
        });
        const int want = std::max(4, int(double(order.size()) * kGrowth));
        int added = 0;
        for (int32_t t : rank) {
            if (added >= want || int(order.size()) >= count) break;
            const Worst& W = worst[size_t(t)];
            if (W.pixel < 0 || W.max <= kNegligibleError * double(nc) || is_vertex[size_t(W.pixel)]) continue;
            is_vertex[size_t(W.pixel)] = 1;
            order.push_back(W.pixel);
            ++added;
        }
        if (added == 0) break;  // the fit is exact everywhere
    }
    return order;
}

}  // namespace gtri
