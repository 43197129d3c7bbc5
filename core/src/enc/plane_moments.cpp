#include "enc/plane_moments.h"

namespace gtri {

PlaneMoments::PlaneMoments(const std::vector<const float*>& planes, int w, int h)
    : planes_(planes), w_(w), h_(h), channels_(planes.size()), row_(size_t(w) + 1),
      data_(size_t(h) * row_ * channels_ * 3, 0.0) {
    // Sums restart at every row: x f stays below w^2 / 2, so a difference of
    // two prefixes keeps about 1e-16 w^2 of absolute rounding.
    for (size_t y = 0; y < size_t(h); ++y)
        for (size_t c = 0; c < channels_; ++c) {
            const float* f = planes[c] + y * size_t(w);
            double s = 0, sx = 0, s2 = 0;
            double* out = &data_[(y * row_ * channels_ + c) * 3];
            const size_t stride = channels_ * 3;
            for (size_t x = 0; x < size_t(w); ++x) {
                const double v = f[x];
                s += v;
                sx += double(x) * v;
                s2 += v * v;
                double* o = out + (x + 1) * stride;
                o[0] = s;
                o[1] = sx;
                o[2] = s2;
            }
        }
}

}  // namespace gtri
