#include "common/plane_resample.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace gtri {

namespace {
// Output pixel i of n over src: the source pixels x with centre x + 1/2 in
// [i src / n, (i + 1) src / n], i.e. 2 n x + n >= 2 i src and
// 2 n x + n <= 2 (i + 1) src.
void footprint(int64_t i, int64_t n, int64_t src, int& first, int& last) {
    const int64_t lo = 2 * i * src - n, hi = 2 * (i + 1) * src - n;  // 2 n x in [lo, hi]
    first = int(std::max<int64_t>(0, (lo + 2 * n - 1) / (2 * n)));
    last = int(std::min<int64_t>(src - 1, hi / (2 * n)));
}
}  // namespace

void add_resampled(const float* src, int src_w, int src_h, int channels, int out_w, int out_h, float* dst) {
    const size_t sn = size_t(src_w) * size_t(src_h), on = size_t(out_w) * size_t(out_h);
    if (out_w <= src_w && out_h <= src_h) {
        std::vector<int> x0(static_cast<size_t>(out_w)), x1(static_cast<size_t>(out_w));
        for (int i = 0; i < out_w; ++i) footprint(i, out_w, src_w, x0[size_t(i)], x1[size_t(i)]);
        for (int c = 0; c < channels; ++c)
            for (int j = 0; j < out_h; ++j) {
                int y0, y1;
                footprint(j, out_h, src_h, y0, y1);
                for (int i = 0; i < out_w; ++i) {
                    double sum = 0;
                    for (int y = y0; y <= y1; ++y)
                        for (int x = x0[size_t(i)]; x <= x1[size_t(i)]; ++x)
                            sum += src[size_t(c) * sn + size_t(y) * src_w + x];
                    const int count = (y1 - y0 + 1) * (x1[size_t(i)] - x0[size_t(i)] + 1);
                    dst[size_t(c) * on + size_t(j) * out_w + i] += float(sum / count);
                }
            }
        return;
    }
    for (int c = 0; c < channels; ++c)
        for (int j = 0; j < out_h; ++j) {
            const double v = std::clamp((j + 0.5) * src_h / out_h - 0.5, 0.0, double(src_h - 1));
            const int ya = int(v), yb = std::min(ya + 1, src_h - 1);
            const float fy = float(v - ya);
            for (int i = 0; i < out_w; ++i) {
                const double u = std::clamp((i + 0.5) * src_w / out_w - 0.5, 0.0, double(src_w - 1));
                const int xa = int(u), xb = std::min(xa + 1, src_w - 1);
                const float fx = float(u - xa);
                const float* p = src + size_t(c) * sn;
                const float top = p[size_t(ya) * src_w + xa] * (1 - fx) + p[size_t(ya) * src_w + xb] * fx;
                const float bottom = p[size_t(yb) * src_w + xa] * (1 - fx) + p[size_t(yb) * src_w + xb] * fx;
                dst[size_t(c) * on + size_t(j) * out_w + i] += top * (1 - fy) + bottom * fy;
            }
        }
}

}  // namespace gtri
