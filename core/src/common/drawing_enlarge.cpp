#include "common/drawing_enlarge.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/plane_resample.h"

namespace gtri {

namespace {

// A step's colours are at least 0.1 apart (|B - A|^2 over the channels).
constexpr double kMinContrast2 = 0.01;
// Its two sides: within 0.2 of A and of B (in t, 0 at A, 1 at B).
constexpr double kSideTolerance = 0.2;
// A partly covered pixel: t in (0.25, 0.75).
constexpr double kPartial = 0.25;
// The steepening at most: the edge's ramp halved.
constexpr double kMaxSteepening = 2.0;

struct Neighbourhood {
    int w, h, channels;
    const float* src;
    size_t n;
    float at(int c, int x, int y) const {
        x = std::clamp(x, 0, w - 1);
        y = std::clamp(y, 0, h - 1);
        return src[size_t(c) * n + size_t(y) * w + x];
    }
};

}  // namespace

void enlarge_drawing(const float* src, int src_w, int src_h, int channels, int out_w, int out_h, float* dst) {
    const size_t sn = size_t(src_w) * size_t(src_h), on = size_t(out_w) * size_t(out_h);
    std::fill(dst, dst + on * size_t(channels), 0.0f);
    add_resampled(src, src_w, src_h, channels, out_w, out_h, dst);
    const Neighbourhood nb{src_w, src_h, channels, src, sn};

    // Per source pixel: the sum of its channels (its brightness), the
    // neighbourhood's darkest (A) and brightest (B) pixel, |B - A|^2,
    // whether it is partly covered, whether it is on a step, and for a
    // step pixel each channel's range over the neighbourhood.
    std::vector<double> brightness(sn);
    for (size_t i = 0; i < sn; ++i) {
        double sum = 0;
        for (int c = 0; c < channels; ++c) sum += src[size_t(c) * sn + i];
        brightness[i] = sum;
    }
    auto t_of = [&](int x, int y, int ax, int ay, int bx, int by, double n2) {
        double dot = 0;
        for (int c = 0; c < channels; ++c)
            dot += (double(nb.at(c, x, y)) - nb.at(c, ax, ay)) * (double(nb.at(c, bx, by)) - nb.at(c, ax, ay));
        return dot / n2;
    };
    std::vector<int32_t> side_a(sn), side_b(sn);
    std::vector<double> contrast2(sn);
    std::vector<uint8_t> partial(sn, 0), step(sn, 0);
    std::vector<float> lo(sn * size_t(channels)), hi(sn * size_t(channels));
    for (int y = 0; y < src_h; ++y)
        for (int x = 0; x < src_w; ++x) {
            const size_t i = size_t(y) * src_w + x;
            int ax = x, ay = y, bx = x, by = y;
            double amin = brightness[i], bmax = amin;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int xx = std::clamp(x + dx, 0, src_w - 1), yy = std::clamp(y + dy, 0, src_h - 1);
                    const double m = brightness[size_t(yy) * src_w + xx];
                    if (m < amin) amin = m, ax = xx, ay = yy;
                    if (m > bmax) bmax = m, bx = xx, by = yy;
                }
            double n2 = 0;
            for (int c = 0; c < channels; ++c) {
                const double d = double(nb.at(c, bx, by)) - nb.at(c, ax, ay);
                n2 += d * d;
            }
            side_a[i] = ay * src_w + ax;
            side_b[i] = by * src_w + bx;
            contrast2[i] = n2;
            if (n2 <= kMinContrast2) continue;
            const double t = t_of(x, y, ax, ay, bx, by, n2);
            partial[i] = t > kPartial && t < 1 - kPartial;
        }
    for (int y = 0; y < src_h; ++y)
        for (int x = 0; x < src_w; ++x) {
            const size_t i = size_t(y) * src_w + x;
            const double n2 = contrast2[i];
            if (n2 <= kMinContrast2) continue;
            bool near_partial = false;
            for (int dy = -1; dy <= 1 && !near_partial; ++dy)
                for (int dx = -1; dx <= 1 && !near_partial; ++dx)
                    near_partial = partial[size_t(std::clamp(y + dy, 0, src_h - 1)) * src_w +
                                           size_t(std::clamp(x + dx, 0, src_w - 1))] != 0;
            if (!near_partial) continue;
            const int ax = side_a[i] % src_w, ay = side_a[i] / src_w;
            const int bx = side_b[i] % src_w, by = side_b[i] / src_w;
            for (const auto& d : {std::array<int, 2>{1, 0}, {0, 1}, {1, 1}, {1, -1}}) {
                const double t1 = t_of(x + d[0], y + d[1], ax, ay, bx, by, n2);
                const double t0 = t_of(x - d[0], y - d[1], ax, ay, bx, by, n2);
                if (std::min(t0, t1) < kSideTolerance && std::max(t0, t1) > 1 - kSideTolerance) step[i] = 1;
            }
            if (!step[i]) continue;
            for (int c = 0; c < channels; ++c) {
                float l = nb.at(c, x, y), u = l;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const float v = nb.at(c, x + dx, y + dy);
                        l = std::min(l, v);
                        u = std::max(u, v);
                    }
                lo[size_t(c) * sn + i] = l;
                hi[size_t(c) * sn + i] = u;
            }
        }

    const double k = std::clamp(std::min(double(out_w) / src_w, double(out_h) / src_h), 1.0, kMaxSteepening);
    std::vector<double> a(static_cast<size_t>(channels)), d(static_cast<size_t>(channels));
    for (int j = 0; j < out_h; ++j) {
        const int sy = std::min(int(int64_t(2 * j + 1) * src_h / (2 * int64_t(out_h))), src_h - 1);
        for (int i = 0; i < out_w; ++i) {
            const int sx = std::min(int(int64_t(2 * i + 1) * src_w / (2 * int64_t(out_w))), src_w - 1);
            const size_t s = size_t(sy) * src_w + sx;
            if (!step[s]) continue;
            const size_t o = size_t(j) * out_w + i;
            double n2 = 0, dot = 0;
            for (int c = 0; c < channels; ++c) {
                a[size_t(c)] = src[size_t(c) * sn + size_t(side_a[s])];
                d[size_t(c)] = src[size_t(c) * sn + size_t(side_b[s])] - a[size_t(c)];
                n2 += d[size_t(c)] * d[size_t(c)];
                dot += (dst[size_t(c) * on + o] - a[size_t(c)]) * d[size_t(c)];
            }
            const double t = dot / n2;
            const double steep = std::clamp((t - 0.5) * k + 0.5, 0.0, 1.0);
            for (int c = 0; c < channels; ++c) {
                const double v = dst[size_t(c) * on + o] + (steep - t) * d[size_t(c)];
                dst[size_t(c) * on + o] =
                    float(std::clamp(v, double(lo[size_t(c) * sn + s]), double(hi[size_t(c) * sn + s])));
            }
        }
    }
}

}  // namespace gtri
