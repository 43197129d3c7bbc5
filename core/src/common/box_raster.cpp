#include "common/box_raster.h"

#include <algorithm>

#include "common/parallel.h"
#include "common/raster.h"

namespace gtri {

namespace {

// How source pixel x's square [x, x + 1] splits between the output pixels
// of an axis of `src` source and `out` output pixels (out <= src): the
// first one it meets and the share of its square there (the rest, if any,
// is in the next one). Exact integer arithmetic but for the share.
struct Split {
    int64_t first;
    double share;
};
inline Split split_pixel(int64_t x, int64_t src, int64_t out) {
    const int64_t first = x * out / src;
    const int64_t boundary = (first + 1) * src;  // the next output pixel's start, in units of 1/out source pixel
    const int64_t end = (x + 1) * out;           // the square's end, in the same units
    if (end <= boundary) return {first, 1.0};
    return {first, double(boundary - x * out) / double(out)};
}

}  // namespace

BoxAccumulator::BoxAccumulator(int src_w, int src_h, int grid_w, int out_w, int out_h, int channels, float* planes)
    : src_w_(src_w), src_h_(src_h), grid_w_(grid_w), out_w_(out_w), out_h_(out_h), channels_(channels), planes_(planes),
      wide_(uint64_t(src_w) * uint64_t(src_h) > 256 * uint64_t(out_w) * uint64_t(out_h)) {
    // Sums of up to 256 source pixels a cell go straight into the output's
    // floats; larger footprints into doubles (their cells are few).
    const size_t n = size_t(out_w) * size_t(out_h) * size_t(channels);
    if (wide_) sums_.assign(n, 0.0);
    else std::fill(planes, planes + n, 0.0f);
    // Per output column: the source pixels wholly inside it and the ones
    // its ends cut, with their shares (so a run needs no division).
    columns_.resize(size_t(out_w));
    const int64_t W = src_w, O = out_w;
    for (int64_t i = 0; i < O; ++i) {
        Column& col = columns_[size_t(i)];
        const int64_t lo_n = i * W, hi_n = (i + 1) * W;  // in units of 1/O source pixel
        col.full0 = int32_t((lo_n + O - 1) / O);
        col.full1 = int32_t(hi_n / O - 1);
        col.cut0 = lo_n % O != 0 ? int32_t(lo_n / O) : -1;
        col.cut0_share = col.cut0 >= 0 ? double((lo_n / O + 1) * O - lo_n) / double(O) : 0.0;
        col.cut1 = hi_n % O != 0 ? int32_t(hi_n / O) : -1;
        col.cut1_share = col.cut1 >= 0 ? double(hi_n - (hi_n / O) * O) / double(O) : 0.0;
    }
    column_of_.resize(size_t(src_w));
    share_of_.resize(size_t(src_w));
    for (int64_t x = 0; x < W; ++x) {
        const Split sx = split_pixel(x, W, O);
        column_of_[size_t(x)] = int32_t(sx.first);
        share_of_[size_t(x)] = sx.share;
    }
}

void BoxAccumulator::add_run(int row, double wy, int x0, int n, const double* a, const double* b) {
    if (wide_) add_run_to(sums_.data(), row, wy, x0, n, a, b);
    else add_run_to(planes_, row, wy, x0, n, a, b);
}

template <class Sum>
void BoxAccumulator::add_run_to(Sum* sums, int row, double wy, int x0, int n, const double* a, const double* b) {
    // Pixel x0 + k has value a + b k.
    const size_t cells = size_t(out_w_) * size_t(out_h_);
    Sum* base = sums + size_t(row) * size_t(out_w_);
    const int last = x0 + n - 1;
    auto add = [&](int i, double weight, int k0, int k1) {  // pixels x0 + k0 .. x0 + k1, each of weight `weight`
        if (k1 < k0) return;
        const double count = double(k1 - k0 + 1), ksum = 0.5 * double(k0 + k1) * count;
        for (int c = 0; c < channels_; ++c)
            base[size_t(c) * cells + size_t(i)] += weight * (a[c] * count + b[c] * ksum);
    };
    if (src_w_ < 4 * out_w_) {
        // Output columns under 4 source pixels wide: pixel by pixel (fewer
        // operations than three sums a column).
        for (int k = 0; k < n; ++k) {
            const int x = x0 + k;
            const size_t i = size_t(column_of_[size_t(x)]);
            const double share = share_of_[size_t(x)];
            for (int c = 0; c < channels_; ++c) {
                const double v = wy * (a[c] + b[c] * double(k));
                Sum* cell = base + size_t(c) * cells + i;
                cell[0] += share * v;
                if (share < 1.0) cell[1] += (1.0 - share) * v;
            }
        }
        return;
    }
    const int i0 = column_of_[size_t(x0)], i1 = std::min(out_w_ - 1, column_of_[size_t(last)] + 1);
    for (int i = i0; i <= i1; ++i) {
        const Column& col = columns_[size_t(i)];
        add(i, wy, std::max(col.full0, x0) - x0, std::min(col.full1, last) - x0);
        if (col.cut0 >= x0 && col.cut0 <= last) add(i, wy * col.cut0_share, col.cut0 - x0, col.cut0 - x0);
        if (col.cut1 >= x0 && col.cut1 <= last) add(i, wy * col.cut1_share, col.cut1 - x0, col.cut1 - x0);
    }
}

void BoxAccumulator::add_mesh(const TriMesh& m, const std::vector<std::array<int32_t, 3>>& corner,
                              const std::vector<const float*>& values, int scale, int threads) {
    const int bands = std::max(1, std::min(out_h_, 4 * std::max(1, threads)));
    parallel_jobs(size_t(bands), size_t(std::max(1, threads)), [&](size_t band) {
        const int r0 = int(int64_t(out_h_) * int64_t(band) / bands), r1 = int(int64_t(out_h_) * int64_t(band + 1) / bands);
        // The source rows that reach output rows r0 .. r1 - 1.
        const int64_t y_lo = int64_t(r0) * src_h_ / out_h_, y_hi = (int64_t(r1) * src_h_ + out_h_ - 1) / out_h_ - 1;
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
                    const Split s = split_pixel(y, src_h_, out_h_);
                    if (s.first >= r0 && s.first < r1) add_run(int(s.first), s.share, x0, n, a.data(), b.data());
                    if (s.share < 1.0 && s.first + 1 >= r0 && s.first + 1 < r1)
                        add_run(int(s.first + 1), 1.0 - s.share, x0, n, a.data(), b.data());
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
    const Split sx = split_pixel(x, src_w_, out_w_), sy = split_pixel(y, src_h_, out_h_);
    const size_t cells = size_t(out_w_) * size_t(out_h_);
    for (int dj = 0; dj < 2; ++dj) {
        const double wy = dj ? 1.0 - sy.share : sy.share;
        if (wy <= 0) continue;
        for (int di = 0; di < 2; ++di) {
            const double wx = di ? 1.0 - sx.share : sx.share;
            if (wx <= 0) continue;
            const size_t cell = size_t(sy.first + dj) * size_t(out_w_) + size_t(sx.first + di);
            for (int c = 0; c < channels_; ++c) {
                const double v = wx * wy * double(delta[c]);
                if (wide_) sums_[size_t(c) * cells + cell] += v;
                else planes_[size_t(c) * cells + cell] += float(v);
            }
        }
    }
}

void BoxAccumulator::finish() {
    // Every output pixel's footprint holds (w / out_w) (h / out_h) source pixels' area.
    const double scale = double(out_w_) * double(out_h_) / (double(src_w_) * double(src_h_));
    const size_t n = size_t(out_w_) * size_t(out_h_) * size_t(channels_);
    if (wide_) {
        for (size_t k = 0; k < n; ++k) planes_[k] = float(sums_[k] * scale);
    } else {
        for (size_t k = 0; k < n; ++k) planes_[k] = float(double(planes_[k]) * scale);
    }
}

}  // namespace gtri
