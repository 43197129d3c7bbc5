#include "common/wavelet.h"

#include <algorithm>
#include <cmath>

namespace gtri {

namespace {
// JPEG 2000 Part 1, Annex F: the lifting steps of the 9/7 filter and its scaling.
constexpr float kAlpha = -1.586134342059924f;
constexpr float kBeta = -0.052980118572961f;
constexpr float kGamma = 0.882911075530934f;
constexpr float kDelta = 0.443506852043971f;
constexpr float kK = 1.230174104914001f;

// The lines are transformed `cols` at a time, interleaved in a buffer
// (sample i of line j at x[i * cols + j]), 16 at a time: for the columns a
// strided read of one column touches a cache line for every sample and a
// batch uses the whole line; for the rows the batch makes the lifting
// loops vectorise. Every line sees the same arithmetic, element by
// element, however many share the buffer.
constexpr int kColumnBatch = 16;

// One lifting step on the samples of one parity (odd: predict, even:
// update), the missing neighbours mirrored (whole-sample symmetry).
inline void lift(float* x, int n, int cols, int parity, float c) {
    for (int i = parity; i < n; i += 2) {
        const float* left = x + size_t(i > 0 ? i - 1 : 1) * size_t(cols);
        const float* right = x + size_t(i + 1 < n ? i + 1 : i - 1) * size_t(cols);
        float* row = x + size_t(i) * size_t(cols);
        for (int j = 0; j < cols; ++j) row[j] += c * (left[j] + right[j]);
    }
}

inline void scale(float* x, int n, int cols, float even, float odd) {
    for (int i = 0; i < n; ++i) {
        const float k = (i & 1) ? odd : even;
        float* row = x + size_t(i) * size_t(cols);
        for (int j = 0; j < cols; ++j) row[j] *= k;
    }
}

void forward_lines(float* x, int n, int cols) {
    lift(x, n, cols, 1, kAlpha);
    lift(x, n, cols, 0, kBeta);
    lift(x, n, cols, 1, kGamma);
    lift(x, n, cols, 0, kDelta);
    scale(x, n, cols, 1.0f / kK, kK);
}

void inverse_lines(float* x, int n, int cols) {
    scale(x, n, cols, kK, 1.0f / kK);
    lift(x, n, cols, 0, -kDelta);
    lift(x, n, cols, 1, -kGamma);
    lift(x, n, cols, 0, -kBeta);
    lift(x, n, cols, 1, -kAlpha);
}

// `cols` lines of n samples each, sample i of line j at p + i * stride +
// j * line_stride, forward or inverse: the interleaved samples in, the low
// half first in the plane out (and back).
void transform_lines(float* p, int n, size_t stride, size_t line_stride, int cols, std::vector<float>& buf,
                     bool forward) {
    if (n < 2) return;
    buf.resize(size_t(n) * size_t(cols));
    float* x = buf.data();
    const int low = (n + 1) / 2;
    auto plane_index = [&](int i) { return size_t((i & 1) ? low + i / 2 : i / 2); };
    if (line_stride == 1) {  // adjacent columns: a row of the buffer at a time
        auto in_buf = [&](int i) { return x + size_t(i) * size_t(cols); };
        if (forward) {
            for (int i = 0; i < n; ++i) std::copy(p + size_t(i) * stride, p + size_t(i) * stride + cols, in_buf(i));
            forward_lines(x, n, cols);
            for (int i = 0; i < n; ++i)
                std::copy(in_buf(i), in_buf(i) + cols, p + plane_index(i) * stride);
        } else {
            for (int i = 0; i < n; ++i)
                std::copy(p + plane_index(i) * stride, p + plane_index(i) * stride + cols, in_buf(i));
            inverse_lines(x, n, cols);
            for (int i = 0; i < n; ++i) std::copy(in_buf(i), in_buf(i) + cols, p + size_t(i) * stride);
        }
        return;
    }
    // Lines apart (rows, stride 1): each line read and written along itself.
    for (int j = 0; j < cols; ++j) {
        const float* line = p + size_t(j) * line_stride;
        for (int i = 0; i < n; ++i)
            x[size_t(i) * size_t(cols) + size_t(j)] = forward ? line[size_t(i) * stride] : line[plane_index(i) * stride];
    }
    if (forward) forward_lines(x, n, cols);
    else inverse_lines(x, n, cols);
    for (int j = 0; j < cols; ++j) {
        float* line = p + size_t(j) * line_stride;
        for (int i = 0; i < n; ++i)
            line[(forward ? plane_index(i) : size_t(i)) * stride] = x[size_t(i) * size_t(cols) + size_t(j)];
    }
}

// One level's pass over the rows (lw samples each, lh of them) or over the
// columns of the plane of row stride w, kColumnBatch lines at a time.
void transform_rows(float* plane, int lw, int lh, int w, std::vector<float>& buf, bool forward) {
    for (int y = 0; y < lh; y += kColumnBatch)
        transform_lines(plane + size_t(y) * w, lw, 1, size_t(w), std::min(kColumnBatch, lh - y), buf, forward);
}

void transform_columns(float* plane, int lw, int lh, int w, std::vector<float>& buf, bool forward) {
    for (int x = 0; x < lw; x += kColumnBatch)
        transform_lines(plane + x, lh, size_t(w), 1, std::min(kColumnBatch, lw - x), buf, forward);
}

inline int shrink(int n, int l) {
    for (int i = 0; i < l; ++i) n = (n + 1) / 2;
    return n;
}

// Squared norms of the 1D synthesis functions of this filter: kLowEnergy[l]
// of a level-l low coefficient, kHighEnergy[l] of a level-l detail one
// (l = 1 .. 6), measured by inverse-transforming unit impulses far from the
// borders (tests/test_texture.cpp measures them again). Constants, not
// computed at run time, so that every decoder scales alike (docs/FORMAT.md).
constexpr double kLowEnergy[kMaxWaveletLevels + 1] = {1.0,           1.96590725531, 4.1224102344, 8.41674323737,
                                                      16.9355657806, 33.9249141837, 67.8771305801};
constexpr double kHighEnergy[kMaxWaveletLevels + 1] = {1.0,           0.520218122555, 0.967215944275, 2.07925537334,
                                                       4.30048060121, 8.6867192037,   17.4188366633};
}  // namespace

int wavelet_levels(int w, int h) {
    int levels = 0;
    while (levels < kMaxWaveletLevels && shrink(std::min(w, h), levels + 1) >= 8) ++levels;
    return levels;
}

int band_count(int levels) { return 1 + 3 * levels; }

int band_level(int levels, int b) { return b == 0 ? levels : levels - (b - 1) / 3; }

int band_orientation(int levels, int b) {
    (void)levels;
    return b == 0 ? 0 : 1 + (b - 1) % 3;
}

BandRect band_rect(int w, int h, int levels, int b) {
    const int l = band_level(levels, b);
    const int lw = shrink(w, l), lh = shrink(h, l);  // this level's low band
    const int pw = shrink(w, l - 1), ph = shrink(h, l - 1);  // the level above it
    switch (band_orientation(levels, b)) {
        case 0: return {0, 0, lw, lh};
        case 1: return {lw, 0, pw - lw, lh};
        case 2: return {0, lh, lw, ph - lh};
        default: return {lw, lh, pw - lw, ph - lh};
    }
}

void forward_dwt97(float* plane, int w, int h, int levels) {
    std::vector<float> buf;
    for (int l = 0; l < levels; ++l) {
        const int lw = shrink(w, l), lh = shrink(h, l);
        transform_rows(plane, lw, lh, w, buf, true);
        transform_columns(plane, lw, lh, w, buf, true);
    }
}

void inverse_dwt97(float* plane, int w, int h, int levels) {
    std::vector<float> buf;
    for (int l = levels - 1; l >= 0; --l) {
        const int lw = shrink(w, l), lh = shrink(h, l);
        transform_columns(plane, lw, lh, w, buf, false);
        transform_rows(plane, lw, lh, w, buf, false);
    }
}

double band_energy(int levels, int b) {
    const int l = band_level(levels, b);
    switch (band_orientation(levels, b)) {
        case 0: return kLowEnergy[l] * kLowEnergy[l];
        case 3: return kHighEnergy[l] * kHighEnergy[l];
        default: return kLowEnergy[l] * kHighEnergy[l];
    }
}

}  // namespace gtri
