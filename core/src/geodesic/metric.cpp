#include "geodesic/metric.h"

#include <algorithm>
#include <cmath>

namespace gtri {

void eigen_split(const Tensor2& T, double& mu1, double& mu2, double& e1x, double& e1y) {
    const double tr = T.xx + T.yy;
    const double diff = T.xx - T.yy;
    const double disc = std::sqrt(diff * diff + 4.0 * T.xy * T.xy);
    mu1 = 0.5 * (tr - disc);
    mu2 = 0.5 * (tr + disc);
    // Eigenvector of mu1: (xy, mu1 - xx) or (mu1 - yy, xy), whichever is larger.
    double ax = T.xy, ay = mu1 - T.xx;
    double bx = mu1 - T.yy, by = T.xy;
    double na = ax * ax + ay * ay, nb = bx * bx + by * by;
    if (na < nb) { ax = bx; ay = by; na = nb; }
    if (na <= 1e-300) { e1x = 1.0; e1y = 0.0; return; }
    double inv = 1.0 / std::sqrt(na);
    e1x = ax * inv;
    e1y = ay * inv;
}

// Separable Gaussian blur of a double plane, clamped borders. Both passes run
// tap by tap over whole rows so the inner loops are contiguous and vectorize.
static void gaussian_blur(std::vector<double>& v, int w, int h, double sigma) {
    if (sigma <= 0) return;
    const int r = int(std::ceil(3.0 * sigma));
    std::vector<double> k(size_t(2 * r + 1));
    double s = 0;
    for (int i = -r; i <= r; ++i) s += k[size_t(i + r)] = std::exp(-0.5 * i * i / (sigma * sigma));
    for (double& x : k) x /= s;
    const size_t W = size_t(w);
    std::vector<double> tmp(v.size()), padded(W + 2 * size_t(r)), acc(W);
    for (int y = 0; y < h; ++y) {
        const double* row = &v[size_t(y) * W];
        for (int x = -r; x < w + r; ++x) padded[size_t(x + r)] = row[std::clamp(x, 0, w - 1)];
        double* out = &tmp[size_t(y) * W];
        std::fill(out, out + W, 0.0);
        for (int i = 0; i <= 2 * r; ++i) {
            const double ki = k[size_t(i)];
            const double* src = &padded[size_t(i)];
            for (size_t x = 0; x < W; ++x) out[x] += ki * src[x];
        }
    }
    for (int y = 0; y < h; ++y) {
        std::fill(acc.begin(), acc.end(), 0.0);
        for (int i = -r; i <= r; ++i) {
            const double ki = k[size_t(i + r)];
            const double* src = &tmp[size_t(std::clamp(y + i, 0, h - 1)) * W];
            for (size_t x = 0; x < W; ++x) acc[x] += ki * src[x];
        }
        std::copy(acc.begin(), acc.end(), &v[size_t(y) * W]);
    }
}

std::vector<Tensor2> structure_tensor(const std::vector<const float*>& planes, int w, int h,
                                      double sigma_pixels) {
    const size_t n = size_t(w) * size_t(h);
    const double scale = double(std::max(w, h));  // d/dx in unit-square units
    std::vector<double> txx(n, 0.0), txy(n, 0.0), tyy(n, 0.0);
    for (const float* f : planes) {
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                int x0 = std::max(x - 1, 0), x1 = std::min(x + 1, w - 1);
                int y0 = std::max(y - 1, 0), y1 = std::min(y + 1, h - 1);
                double gx = x1 > x0 ? (f[size_t(y) * w + x1] - f[size_t(y) * w + x0]) / (x1 - x0) : 0.0;
                double gy = y1 > y0 ? (f[size_t(y1) * w + x] - f[size_t(y0) * w + x]) / (y1 - y0) : 0.0;
                gx *= scale;
                gy *= scale;
                size_t i = size_t(y) * w + x;
                txx[i] += gx * gx;
                txy[i] += gx * gy;
                tyy[i] += gy * gy;
            }
    }
    gaussian_blur(txx, w, h, sigma_pixels);
    gaussian_blur(txy, w, h, sigma_pixels);
    gaussian_blur(tyy, w, h, sigma_pixels);
    std::vector<Tensor2> T(n);
    for (size_t i = 0; i < n; ++i) T[i] = {txx[i], txy[i], tyy[i]};
    return T;
}

MetricField make_metric(const std::vector<const float*>& planes, int w, int h, const MetricParams& p) {
    MetricField m;
    m.width = w;
    m.height = h;
    m.pixel = 1.0 / double(std::max(w, h));
    std::vector<Tensor2> T = structure_tensor(planes, w, h, p.sigma_pixels);
    m.H.resize(T.size());
    std::vector<double> L1(T.size()), L2(T.size()), EX(T.size()), EY(T.size());
    for (size_t i = 0; i < T.size(); ++i) {
        double mu1, mu2;
        eigen_split(T[i], mu1, mu2, EX[i], EY[i]);
        mu1 = std::max(mu1, 0.0);
        mu2 = std::max(mu2, mu1);
        L1[i] = std::pow(p.epsilon + mu1, p.alpha);
        L2[i] = std::pow(p.epsilon + mu2, p.alpha);
    }
    double floor_value = 0.0;
    if (p.max_density_ratio > 0 && !L2.empty()) {
        std::vector<double> sorted = L2;
        size_t k = std::min(sorted.size() - 1, size_t(0.99 * double(sorted.size())));
        std::nth_element(sorted.begin(), sorted.begin() + long(k), sorted.end());
        floor_value = sorted[k] / p.max_density_ratio;
    }
    for (size_t i = 0; i < T.size(); ++i) {
        const double ex = EX[i], ey = EY[i];
        double l2 = std::max(L2[i], floor_value);
        double l1 = std::max({L1[i], floor_value, l2 / p.max_anisotropy});
        // H = l1 e1 e1^T + l2 e2 e2^T with e2 = e1 rotated by 90 degrees.
        double d = l1 - l2;
        m.H[i] = {l2 + d * ex * ex, d * ex * ey, l2 + d * ey * ey};
    }
    return m;
}

MetricField constant_metric(int w, int h, const Tensor2& H, double pixel) {
    MetricField m;
    m.width = w;
    m.height = h;
    m.pixel = pixel;
    m.H.assign(size_t(w) * size_t(h), H);
    return m;
}

}  // namespace gtri
