#include "common/box_raster.h"

#include <algorithm>

#include "common/parallel.h"
#include "common/raster.h"

namespace gtri {

BoxAccumulator::Axis::Axis(int64_t src, int64_t out)
    : cell(size_t(src)), tie(size_t(src), 0), first(size_t(out)), last(size_t(out)) {
    // Centre x + 1/2 is in output pixel i when 2 i src <= (2 x + 1) out <=
    // 2 (i + 1) src: exact integers.
    for (int64_t x = 0; x < src; ++x) {
        const int64_t c = (2 * x + 1) * out;
        int64_t i = std::min(out - 1, c / (2 * src));
        const bool on_boundary = c % (2 * src) == 0;
        if (on_boundary && i > 0 && c == 2 * i * src) {
            // On the boundary between i - 1 and i: in both.
            --i;
            tie[size_t(x)] = 1;
        }
        cell[size_t(x)] = int32_t(i);
    }
    for (int64_t i = 0; i < out; ++i) {
        // The first centre at or after 2 i src / out and the last at or before 2 (i + 1) src / out.
        const int64_t lo = (2 * i * src - out + 2 * out - 1) / (2 * out);  // ceil((2 i src - out) / (2 out))
        const int64_t hi = (2 * (i + 1) * src - out) / (2 * out);
        first[size_t(i)] = int32_t(std::max<int64_t>(0, lo));
        last[size_t(i)] = int32_t(std::min(src - 1, hi));
    }
}

BoxAccumulator::BoxAccumulator(int src_w, int src_h, int grid_w, int out_w, int out_h, int channels, float* planes)
    : src_w_(src_w), src_h_(src_h), grid_w_(grid_w), out_w_(out_w), out_h_(out_h), channels_(channels), planes_(planes),
      xs_(src_w, out_w), ys_(src_h, out_h),
      wide_(uint64_t(src_w) * uint64_t(src_h) > 256 * uint64_t(out_w) * uint64_t(out_h)) {
    // Sums of up to 256 source pixels a cell go straight into the output's
    // floats; larger footprints into doubles (their cells are few).
    const size_t n = size_t(out_w) * size_t(out_h) * size_t(channels);
    if (wide_) sums_.assign(n, 0.0);
    else std::fill(planes, planes + n, 0.0f);
}

void BoxAccumulator::add_run(int row, int x0, int n, const double* a, const double* b) {
    if (wide_) add_run_to(sums_.data(), row, x0, n, a, b);
    else add_run_to(planes_, row, x0, n, a, b);
}

template <class Sum>
void BoxAccumulator::add_run_to(Sum* sums, int row, int x0, int n, const double* a, const double* b) {
    // Pixel x0 + k has value a + b k.
    const size_t cells = size_t(out_w_) * size_t(out_h_);
    Sum* base = sums + size_t(row) * size_t(out_w_);
    const int last = x0 + n - 1;
    if (src_w_ < 4 * out_w_) {
        // Output columns under 4 source pixels wide: pixel by pixel (fewer
        // operations than a sum a column).
        for (int k = 0; k < n; ++k) {
            const int x = x0 + k;
            const size_t i = size_t(xs_.cell[size_t(x)]);
            const bool tie = xs_.tie[size_t(x)] != 0;
            for (int c = 0; c < channels_; ++c) {
                const double v = a[c] + b[c] * double(k);
                Sum* cell = base + size_t(c) * cells + i;
                cell[0] += Sum(v);
                if (tie) cell[1] += Sum(v);
            }
        }
        return;
    }
    const int i0 = xs_.cell[size_t(x0)], i1 = xs_.cell[size_t(last)] + xs_.tie[size_t(last)];
    for (int i = i0; i <= i1; ++i) {
        const int k0 = std::max(xs_.first[size_t(i)], x0) - x0, k1 = std::min(xs_.last[size_t(i)], last) - x0;
        if (k1 < k0) continue;
        const double count = double(k1 - k0 + 1), ksum = 0.5 * double(k0 + k1) * count;
        for (int c = 0; c < channels_; ++c) base[size_t(c) * cells + size_t(i)] += Sum(a[c] * count + b[c] * ksum);
    }
}

void BoxAccumulator::add_mesh(const TriMesh& m, const std::vector<std::array<int32_t, 3>>& corner,
                              const std::vector<const float*>& values, int scale, int threads) {
    const int bands = std::max(1, std::min(out_h_, 4 * std::max(1, threads)));
    parallel_jobs(size_t(bands), size_t(std::max(1, threads)), [&](size_t band) {
        const int r0 = int(int64_t(out_h_) * int64_t(band) / bands), r1 = int(int64_t(out_h_) * int64_t(band + 1) / bands);
        // The source rows that reach output rows r0 .. r1 - 1.
        const int64_t y_lo = ys_.first[size_t(r0)], y_hi = ys_.last[size_t(r1 - 1)];
        const size_t nc = size_t(channels_);
        std::vector<double> a(nc), b(nc);
        for (size_t t = 0; t < m.tris.size(); ++t) {
            const auto& T = m.tris[t];
            const int32_t ymin = std::min({m.vertices[size_t(T[0])][1], m.vertices[size_t(T[1])][1], m.vertices[size_t(T[2])][1]});
            const int32_t ymax = std::max({m.vertices[size_t(T[0])][1], m.vertices[size_t(T[1])][1], m.vertices[size_t(T[2])][1]});
            if (int64_t(ymax) < y_lo * scale || int64_t(ymin) > y_hi * scale + (scale - 1)) continue;
            const auto& C = corner[t];
            raster_triangle_runs(
                m, int(t), grid_w_,
                [&](size_t p, int n, double w0, double w1, double a0, double a1, double inv) {
                    const int y = int(p / size_t(grid_w_)), x0 = int(p % size_t(grid_w_));
                    if (y < y_lo || y > y_hi || y >= src_h_ || x0 >= src_w_) return;
                    n = std::min(n, src_w_ - x0);
                    // value(k) = v2 + (v0 - v2) b0 + (v1 - v2) b1 with b0 = (w0 + k a0) inv, b1 = (w1 + k a1) inv.
                    for (int c = 0; c < channels_; ++c) {
                        const double v0 = values[size_t(c)][size_t(C[0])], v1 = values[size_t(c)][size_t(C[1])],
                                     v2 = values[size_t(c)][size_t(C[2])];
                        a[size_t(c)] = v2 + (v0 - v2) * w0 * inv + (v1 - v2) * w1 * inv;
                        b[size_t(c)] = (v0 - v2) * a0 * inv + (v1 - v2) * a1 * inv;
                    }
                    const int j = ys_.cell[size_t(y)];
                    if (j >= r0 && j < r1) add_run(j, x0, n, a.data(), b.data());
                    if (ys_.tie[size_t(y)] && j + 1 >= r0 && j + 1 < r1) add_run(j + 1, x0, n, a.data(), b.data());
                },
                scale);
        }
    });
    std::vector<float> own(static_cast<size_t>(channels_));
    for (size_t v = 0; v < m.vertices.size(); ++v) {
        const Point& p = m.vertices[v];
        if (!on_pixel_centre(p, scale)) continue;
        for (int c = 0; c < channels_; ++c) own[size_t(c)] = values[size_t(c)][v];
        add_pixel(p[0] / scale, p[1] / scale, own.data());
    }
}

void BoxAccumulator::add_pixel(int x, int y, const float* delta) {
    if (x >= src_w_ || y >= src_h_) return;  // (padding)
    const size_t cells = size_t(out_w_) * size_t(out_h_);
    for (int dj = 0; dj <= ys_.tie[size_t(y)]; ++dj)
        for (int di = 0; di <= xs_.tie[size_t(x)]; ++di) {
            const size_t cell = size_t(ys_.cell[size_t(y)] + dj) * size_t(out_w_) + size_t(xs_.cell[size_t(x)] + di);
            for (int c = 0; c < channels_; ++c) {
                if (wide_) sums_[size_t(c) * cells + cell] += double(delta[c]);
                else planes_[size_t(c) * cells + cell] += delta[c];
            }
        }
}

void BoxAccumulator::finish() {
    const size_t cells = size_t(out_w_) * size_t(out_h_);
    for (int j = 0; j < out_h_; ++j)
        for (int i = 0; i < out_w_; ++i) {
            const size_t cell = size_t(j) * size_t(out_w_) + size_t(i);
            const double count = double(xs_.last[size_t(i)] - xs_.first[size_t(i)] + 1) *
                                 double(ys_.last[size_t(j)] - ys_.first[size_t(j)] + 1);
            for (int c = 0; c < channels_; ++c) {
                const size_t k = size_t(c) * cells + cell;
                planes_[k] = float((wide_ ? sums_[k] : double(planes_[k])) / count);
            }
        }
}

}  // namespace gtri
