#include "geodesic/coarse_seeds.h"

#include <algorithm>
#include <cmath>

#include "geodesic/meshing.h"
#include "geodesic/metric.h"

namespace gtri {

std::vector<int32_t> coarse_farthest_points(const std::vector<const float*>& planes, int w, int h, double alpha,
                                            int count, int factor) {
    if (factor < 2) return {};
    const int cw = (w + factor - 1) / factor, ch = (h + factor - 1) / factor;
    if (cw < 2 || ch < 2 || int64_t(count) > int64_t(cw) * ch) return {};
    // factor x factor means; a short last column or row of cells repeats
    // the image's last column or row.
    const float scale = 1.0f / float(factor * factor);
    std::vector<std::vector<float>> coarse(planes.size(), std::vector<float>(size_t(cw) * size_t(ch)));
    std::vector<const float*> coarse_planes;
    std::vector<float> row(static_cast<size_t>(cw));
    for (size_t c = 0; c < planes.size(); ++c) {
        const float* P = planes[c];
        for (int y = 0; y < ch; ++y) {
            std::fill(row.begin(), row.end(), 0.0f);
            for (int dy = 0; dy < factor; ++dy) {
                const float* R = P + size_t(std::min(factor * y + dy, h - 1)) * size_t(w);
                for (int x = 0; x < cw; ++x) {
                    float sum = 0.0f;
                    for (int dx = 0; dx < factor; ++dx) sum += R[std::min(factor * x + dx, w - 1)];
                    row[size_t(x)] += sum;
                }
            }
            for (int x = 0; x < cw; ++x) coarse[c][size_t(y) * size_t(cw) + size_t(x)] = scale * row[size_t(x)];
        }
        coarse_planes.push_back(coarse[c].data());
    }
    // The smoothing width is in pixels: 1 / factor as many on the coarse grid.
    MetricParams mp = codec_metric_params(alpha);
    mp.sigma_pixels /= double(factor);
    FarthestPointMesher mesher(make_metric(coarse_planes, cw, ch, mp));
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

std::vector<int32_t> half_resolution_farthest_points(const std::vector<const float*>& planes, int w, int h,
                                                     double alpha, int count) {
    return coarse_farthest_points(planes, w, h, alpha, count, 2);
}

}  // namespace gtri
