#include "common/planes.h"

#include "common/huge_pages.h"

#include <algorithm>
#include <cmath>

namespace gtri {

static inline float sanitize(float v) {
    if (std::isnan(v)) return 0.0f;
    return std::clamp(v, -65504.0f, 65504.0f);
}

PlaneLayout plan_layout(int w, int h, int channels, int alpha_channel) {
    PlaneLayout L;
    L.width = w;
    L.height = h;
    L.grid_w = std::max(w, 2);
    L.grid_h = std::max(h, 2);
    L.channels = channels;
    L.alpha = (alpha_channel == channels - 1) ? alpha_channel : -1;
    L.ycocg = channels >= 3 && (L.alpha < 0 || L.alpha >= 3);
    return L;
}

namespace {
constexpr double kLogScale = 16384.0;              // 2^14: below 2^-14 the transfer is near linear
constexpr double kLogNorm = 14.000088052430122;    // log2(1 + 2^14): T(1) = 1
constexpr double kLogMax = 2.1427933364433684;     // T(65504)
// SMPTE ST 2084's constants, exact in binary.
constexpr double kPqM1 = 2610.0 / 16384.0, kPqM2 = 2523.0 / 4096.0 * 128.0;
constexpr double kPqC1 = 3424.0 / 4096.0, kPqC2 = 2413.0 / 4096.0 * 32.0, kPqC3 = 2392.0 / 4096.0 * 32.0;
bool has_log(const PlaneLayout& L, int c) { return (L.log_channels >> c) & 1; }
bool has_pq(const PlaneLayout& L, int c) { return (L.pq_channels >> c) & 1; }

void inverse_transfers(const PlaneLayout& L, Image& out) {
    const size_t n = size_t(out.width) * size_t(out.height);
    for (int c = 0; c < out.channels; ++c) {
        float* p = out.plane(c);
        if (has_log(L, c))
            for (size_t i = 0; i < n; ++i) p[i] = from_log_transfer(p[i]);
        else if (has_pq(L, c))
            for (size_t i = 0; i < n; ++i) p[i] = from_pq_transfer(p[i]);
    }
}
}  // namespace

float to_log_transfer(float v) {
    const double a = std::log2(1.0 + std::fabs(double(v)) * kLogScale) / kLogNorm;
    return float(v < 0 ? -a : a);
}

float from_log_transfer(float t) {
    const double a = std::min(std::fabs(double(t)), kLogMax);
    const double v = (std::exp2(a * kLogNorm) - 1.0) / kLogScale;
    return float(t < 0 ? -v : v);
}

float to_pq_transfer(float v) {
    const double y = std::clamp(double(v) / double(kPqPeak), 0.0, 1.0);
    const double p = std::pow(y, kPqM1);
    return float(std::pow((kPqC1 + kPqC2 * p) / (1.0 + kPqC3 * p), kPqM2));
}

float from_pq_transfer(float t) {
    const double q = std::pow(std::clamp(double(t), 0.0, 1.0), 1.0 / kPqM2);
    const double y = std::pow(std::max(q - kPqC1, 0.0) / (kPqC2 - kPqC3 * q), 1.0 / kPqM1);
    return float(std::min(y, 1.0) * double(kPqPeak));
}

float to_channel_transfer(const PlaneLayout& L, int c, float v) {
    return has_log(L, c) ? to_log_transfer(v) : has_pq(L, c) ? to_pq_transfer(v) : v;
}

std::vector<float> to_coded_planes(const Image& img, const PlaneLayout& L) {
    const size_t gn = size_t(L.grid_w) * size_t(L.grid_h);
    std::vector<float> out(gn * size_t(L.channels));
    for (int c = 0; c < L.channels; ++c) {
        const float* src = img.plane(c);
        float* dst = out.data() + size_t(c) * gn;
        for (int y = 0; y < L.grid_h; ++y)
            for (int x = 0; x < L.grid_w; ++x) {
                int sx = std::min(x, L.width - 1), sy = std::min(y, L.height - 1);
                const float v = sanitize(src[size_t(sy) * L.width + sx]);
                dst[size_t(y) * L.grid_w + x] = to_channel_transfer(L, c, v);
            }
    }
    if (L.ycocg) {
        float* r = out.data();
        float* g = r + gn;
        float* b = g + gn;
        for (size_t i = 0; i < gn; ++i) {
            float R = r[i], G = g[i], B = b[i];
            r[i] = 0.25f * R + 0.5f * G + 0.25f * B;  // Y
            g[i] = 0.5f * (R - B);                    // Co
            b[i] = 0.25f * (2.0f * G - R - B);        // Cg
        }
    }
    return out;
}

static void inverse_ycocg(Image& out) {
    float* r = out.plane(0);
    float* g = out.plane(1);
    float* b = out.plane(2);
    const size_t n = size_t(out.width) * size_t(out.height);
    for (size_t i = 0; i < n; ++i) {
        float Y = r[i], Co = g[i], Cg = b[i];
        float t = Y - Cg;
        r[i] = t + Co;
        g[i] = Y + Cg;
        b[i] = t - Co;
    }
}

void allocate_image(Image& out, int w, int h, int channels) {
    const size_t n = size_t(w) * size_t(h) * size_t(channels);
    if (out.data.capacity() < n) {  // a fresh buffer, not yet touched
        out.data = std::vector<float>();
        out.data.reserve(n);
        advise_huge_pages(out.data.data(), n * sizeof(float));
    }
    out.resize(w, h, channels);
}

void from_coded_planes(const std::vector<float>& coded, const PlaneLayout& L, Image& out) {
    const size_t gn = size_t(L.grid_w) * size_t(L.grid_h);
    allocate_image(out, L.width, L.height, L.channels);
    for (int c = 0; c < L.channels; ++c) {
        const float* src = coded.data() + size_t(c) * gn;
        float* dst = out.plane(c);
        for (int y = 0; y < L.height; ++y)
            for (int x = 0; x < L.width; ++x) dst[size_t(y) * L.width + x] = src[size_t(y) * L.grid_w + x];
    }
    if (L.ycocg) inverse_ycocg(out);
    inverse_transfers(L, out);
}

bool renders_in_place(const PlaneLayout& L) { return L.grid_w == L.width && L.grid_h == L.height; }

void finish_in_place(const PlaneLayout& L, Image& out) {
    if (L.ycocg) inverse_ycocg(out);
    inverse_transfers(L, out);
}

double squared_error(const std::vector<float>& coded, const PlaneLayout& L, const Image& ref,
                     const std::vector<PixelType>& types) {
    const size_t gn = size_t(L.grid_w) * size_t(L.grid_h);
    float quantum[kMaxPlaneChannels];
    for (int c = 0; c < L.channels; ++c) {
        const PixelType as = types[size_t(c)];
        quantum[c] = as == PixelType::UInt8 ? 255.0f : as == PixelType::UInt16 ? 65535.0f : 0.0f;
    }
    double sse = 0;
    for (int y = 0; y < L.height; ++y)
        for (int x = 0; x < L.width; ++x) {
            size_t gi = size_t(y) * L.grid_w + x, ri = size_t(y) * L.width + x;
            float v[kMaxPlaneChannels];
            for (int c = 0; c < L.channels; ++c) v[c] = coded[size_t(c) * gn + gi];
            if (L.ycocg) {
                float Y = v[0], Co = v[1], Cg = v[2], t = Y - Cg;
                v[0] = t + Co;
                v[1] = Y + Cg;
                v[2] = t - Co;
            }
            // (Channels of a transfer are measured in its domain.)
            for (int c = 0; c < L.channels; ++c) {
                if (quantum[c] > 0) v[c] = float(std::lround(std::clamp(v[c], 0.0f, 1.0f) * quantum[c])) / quantum[c];
                const float r = sanitize(ref.plane(c)[ri]);
                double d = double(v[c]) - double(to_channel_transfer(L, c, r));
                sse += d * d;
            }
        }
    return sse;
}

}  // namespace gtri
