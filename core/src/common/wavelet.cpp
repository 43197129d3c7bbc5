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

// One lifting step on the samples of one parity (odd: predict, even:
// update), the missing neighbours mirrored (whole-sample symmetry).
inline void lift(float* x, int n, int parity, float c) {
    for (int i = parity; i < n; i += 2) {
        const float left = i > 0 ? x[i - 1] : x[1];
        const float right = i + 1 < n ? x[i + 1] : x[i - 1];
        x[i] += c * (left + right);
    }
}

void forward_1d(float* x, int n) {
    if (n < 2) return;
    lift(x, n, 1, kAlpha);
    lift(x, n, 0, kBeta);
    lift(x, n, 1, kGamma);
    lift(x, n, 0, kDelta);
    for (int i = 0; i < n; ++i) x[i] *= (i & 1) ? kK : 1.0f / kK;
}

void inverse_1d(float* x, int n) {
    if (n < 2) return;
    for (int i = 0; i < n; ++i) x[i] *= (i & 1) ? 1.0f / kK : kK;
    lift(x, n, 0, -kDelta);
    lift(x, n, 1, -kGamma);
    lift(x, n, 0, -kBeta);
    lift(x, n, 1, -kAlpha);
}

// Strided line <-> interleaved buffer, the low half first in the plane.
void transform_line(float* p, int n, size_t stride, std::vector<float>& buf, bool forward) {
    buf.resize(size_t(n));
    const int low = (n + 1) / 2;
    if (forward) {
        for (int i = 0; i < n; ++i) buf[size_t(i)] = p[size_t(i) * stride];
        forward_1d(buf.data(), n);
        for (int i = 0; i < n; ++i) p[size_t((i & 1) ? low + i / 2 : i / 2) * stride] = buf[size_t(i)];
    } else {
        for (int i = 0; i < n; ++i) buf[size_t(i)] = p[size_t((i & 1) ? low + i / 2 : i / 2) * stride];
        inverse_1d(buf.data(), n);
        for (int i = 0; i < n; ++i) p[size_t(i) * stride] = buf[size_t(i)];
    }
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
        for (int y = 0; y < lh; ++y) transform_line(plane + size_t(y) * w, lw, 1, buf, true);
        for (int x = 0; x < lw; ++x) transform_line(plane + x, lh, size_t(w), buf, true);
    }
}

void inverse_dwt97(float* plane, int w, int h, int levels) {
    std::vector<float> buf;
    for (int l = levels - 1; l >= 0; --l) {
        const int lw = shrink(w, l), lh = shrink(h, l);
        for (int x = 0; x < lw; ++x) transform_line(plane + x, lh, size_t(w), buf, false);
        for (int y = 0; y < lh; ++y) transform_line(plane + size_t(y) * w, lw, 1, buf, false);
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
