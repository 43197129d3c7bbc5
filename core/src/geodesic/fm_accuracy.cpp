#include "geodesic/fm_accuracy.h"

#include <algorithm>
#include <cmath>

#include "geodesic/fast_marching.h"

namespace gtri {

Tensor2 rotated_tensor(double l1, double l2, double angle_deg) {
    const double a = angle_deg * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
    return {l1 * c * c + l2 * s * s, (l1 - l2) * c * s, l1 * s * s + l2 * c * c};
}

DistanceError constant_metric_error(int n, const Tensor2& H) {
    MetricField m = constant_metric(n, n, H, 1.0);
    GeodesicEngine e(m);
    const int c = n / 2;
    e.add_seed(c * n + c, 0);
    const double min_r = 10.0 * (n - 1) / 200.0;
    DistanceError s;
    int count = 0;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const int dx = x - c, dy = y - c;
            if (std::hypot(dx, dy) < min_r) continue;
            const double exact = std::sqrt(H.xx * dx * dx + 2 * H.xy * dx * dy + H.yy * dy * dy);
            const double rel = std::abs(e.distance()[size_t(y) * size_t(n) + size_t(x)] - exact) / exact;
            s.mean += rel;
            s.max = std::max(s.max, rel);
            ++count;
        }
    if (count) s.mean /= count;
    return s;
}

}  // namespace gtri
