#include "geodesic/corner_seeds.h"

#include <algorithm>

#include "geodesic/metric.h"

namespace gtri {

namespace {
// Tensor smoothing in pixels: the corner's position within about a pixel.
constexpr double kCornerSigma = 1.0;
// Weaker maxima (texture, noise) are left out; 0.05 measured better than
// 0.02 and 0.1, sigma 1.0 than 0.7 and 1.5.
constexpr double kCornerFloor = 0.05;
constexpr int kCornerRadius = 3;
}  // namespace

std::vector<int32_t> corner_points(const std::vector<const float*>& planes, int w, int h, int max_count) {
    std::vector<int32_t> out;
    if (w < 8 || h < 8 || max_count <= 0) return out;
    const std::vector<Tensor2> T = structure_tensor(planes, w, h, kCornerSigma);
    std::vector<double> mu(T.size());
    double top = 0;
    for (size_t i = 0; i < T.size(); ++i) {
        double mu2, ex, ey;
        eigen_split(T[i], mu[i], mu2, ex, ey);
        top = std::max(top, mu[i]);
    }
    if (!(top > 0)) return out;
    const int r = kCornerRadius;
    std::vector<std::pair<double, int32_t>> peaks;
    // Not on the image border: its pixels are on the rectangle's boundary,
    // which the sampling's border rule already splits.
    for (int y = 1; y + 1 < h; ++y)
        for (int x = 1; x + 1 < w; ++x) {
            const size_t i = size_t(y) * size_t(w) + size_t(x);
            const double v = mu[i];
            if (v < kCornerFloor * top) continue;
            // A maximum of its window; of equal values the first in raster order.
            bool peak = true;
            for (int dy = -r; dy <= r && peak; ++dy) {
                const int yy = y + dy;
                if (yy < 0 || yy >= h) continue;
                for (int dx = -r; dx <= r; ++dx) {
                    const int xx = x + dx;
                    if ((dx == 0 && dy == 0) || xx < 0 || xx >= w) continue;
                    const double u = mu[size_t(yy) * size_t(w) + size_t(xx)];
                    if (u > v || (u == v && (dy < 0 || (dy == 0 && dx < 0)))) {
                        peak = false;
                        break;
                    }
                }
            }
            if (peak) peaks.push_back({v, int32_t(i)});
        }
    std::sort(peaks.begin(), peaks.end(), [](const auto& a, const auto& b) {
        return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    for (size_t k = 0; k < peaks.size() && int(out.size()) < max_count; ++k) out.push_back(peaks[k].second);
    return out;
}

}  // namespace gtri
