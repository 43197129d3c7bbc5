#include "coarse_seeds.h"

#include <algorithm>
#include <cmath>

#include "meshing.h"
#include "metric.h"

namespace gtri {

std::vector<int32_t> half_resolution_farthest_points(const std::vector<const float*>& planes, int w, int h,
                                                     double alpha, int count) {
    const int cw = (w + 1) / 2, ch = (h + 1) / 2;
    if (cw < 2 || ch < 2 || int64_t(count) > int64_t(cw) * ch) return {};
    // 2x2 means; an odd last column or row repeats itself.
    std::vector<std::vector<float>> half(planes.size(), std::vector<float>(size_t(cw) * size_t(ch)));
    std::vector<const float*> half_planes;
    for (size_t c = 0; c < planes.size(); ++c) {
        const float* P = planes[c];
        for (int y = 0; y < ch; ++y) {
            const size_t r0 = size_t(2 * y) * size_t(w), r1 = size_t(std::min(2 * y + 1, h - 1)) * size_t(w);
            for (int x = 0; x < cw; ++x) {
                const size_t x0 = size_t(2 * x), x1 = size_t(std::min(2 * x + 1, w - 1));
                half[c][size_t(y) * size_t(cw) + size_t(x)] = 0.25f * ((P[r0 + x0] + P[r0 + x1]) + (P[r1 + x0] + P[r1 + x1]));
            }
        }
        half_planes.push_back(half[c].data());
    }
    // The smoothing width is in pixels: half as many on the half grid.
    MetricParams mp = codec_metric_params(alpha);
    mp.sigma_pixels *= 0.5;
    FarthestPointMesher mesher(make_metric(half_planes, cw, ch, mp));
    mesher.sample(count);
    std::vector<int32_t> seeds;
    seeds.reserve(mesher.samples().size());
    std::vector<char> used(size_t(w) * size_t(h), 0);
    for (int32_t q : mesher.samples()) {
        // Integer rounding of q * (w - 1) / (cw - 1): corners to corners.
        const int64_t x = (int64_t(q % cw) * (w - 1) * 2 + (cw - 1)) / (2 * int64_t(cw - 1));
        const int64_t y = (int64_t(q / cw) * (h - 1) * 2 + (ch - 1)) / (2 * int64_t(ch - 1));
        const int32_t p = int32_t(y * w + x);
        if (!used[size_t(p)]) {
            used[size_t(p)] = 1;
            seeds.push_back(p);
        }
    }
    return seeds;
}

}  // namespace gtri
