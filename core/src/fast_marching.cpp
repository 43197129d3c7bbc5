#include "fast_marching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "selling.h"

namespace gtri {

static constexpr double kInf = std::numeric_limits<double>::infinity();
// Pixels within this Chebyshev radius of a seed start from the exact distance
// in the seed's (locally constant) metric: the first-order scheme is least
// accurate next to the point source.
static constexpr int kSeedRadius = 2;

GeodesicEngine::GeodesicEngine(const MetricField& m) : w_(m.width), h_(m.height), pixel_(m.pixel) {
    const size_t n = size_t(w_) * size_t(h_);
    stencil_.resize(n);
    seed_metric_ = m.H;
    std::vector<int32_t> count(n + 1, 0);
    border_band_.assign(n, 0);
    auto inside = [&](int x, int y) { return x >= 0 && y >= 0 && x < w_ && y < h_; };
    for (size_t i = 0; i < n; ++i) {
        const Tensor2& H = m.H[i];
        double det = H.xx * H.yy - H.xy * H.xy;
        SellingStencil s;
        Tensor2 D{H.yy / det, -H.xy / det, H.xx / det};
        if (!(det > 0) || !selling_decompose(D, s)) {
            // Not positive definite (cannot come from make_metric): fall back
            // to an isotropic stencil of the trace.
            double r = 2.0 / std::max(H.xx + H.yy, 1e-300);
            s.offset = {{{1, 0}, {0, 1}, {1, -1}}};
            s.weight = {r, r, 0.0};
        }
        Stencil& st = stencil_[i];
        const int x = int(i % size_t(w_)), y = int(i / size_t(w_));
        for (int k = 0; k < 3; ++k) {
            st.dx[k] = int16_t(s.offset[size_t(k)][0]);
            st.dy[k] = int16_t(s.offset[size_t(k)][1]);
            st.rho[k] = float(std::max(s.weight[size_t(k)], 0.0));
            max_offset_ = std::max({max_offset_, std::abs(int(st.dx[k])), std::abs(int(st.dy[k]))});
            if (st.rho[k] <= 0) continue;
            for (int sgn = -1; sgn <= 1; sgn += 2) {
                int nx = x + sgn * st.dx[k], ny = y + sgn * st.dy[k];
                if (inside(nx, ny)) ++count[size_t(ny) * w_ + nx + 1];
                else border_band_[i] = 1;
            }
        }
        if (border_band_[i])
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    if ((dx || dy) && inside(x + dx, y + dy)) ++count[size_t(y + dy) * w_ + x + dx + 1];
    }
    for (size_t i = 1; i <= n; ++i) count[i] += count[i - 1];
    rev_start_ = count;
    rev_.resize(size_t(count[n]));
    for (size_t i = 0; i < n; ++i) {
        const Stencil& st = stencil_[i];
        const int x = int(i % size_t(w_)), y = int(i / size_t(w_));
        for (int k = 0; k < 3; ++k) {
            if (st.rho[k] <= 0) continue;
            for (int sgn = -1; sgn <= 1; sgn += 2) {
                int nx = x + sgn * st.dx[k], ny = y + sgn * st.dy[k];
                if (inside(nx, ny)) rev_[size_t(count[size_t(ny) * w_ + nx]++)] = int32_t(i);
            }
        }
        if (border_band_[i])
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    if ((dx || dy) && inside(x + dx, y + dy))
                        rev_[size_t(count[size_t(y + dy) * w_ + x + dx]++)] = int32_t(i);
    }
    clear();
}

void GeodesicEngine::clear() {
    const size_t n = size_t(w_) * size_t(h_);
    U_.assign(n, kInf);
    label_.assign(n, -1);
    done_.assign(n, 0);
    wave_ = 0;
    wave_pixels_.clear();
}

double GeodesicEngine::solve(int32_t i, int32_t& label) const {
    const Stencil& st = stencil_[size_t(i)];
    const int x = i % w_, y = i / w_;
    double v[3], r[3];
    int32_t src[3];
    int n = 0;
    for (int k = 0; k < 3; ++k) {
        if (st.rho[k] <= 0) continue;
        double best = kInf;
        int32_t who = -1;
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            int nx = x + sgn * st.dx[k], ny = y + sgn * st.dy[k];
            if (nx < 0 || ny < 0 || nx >= w_ || ny >= h_) continue;
            int32_t j = ny * w_ + nx;
            if (U_[size_t(j)] < best || (U_[size_t(j)] == best && j < who)) {
                best = U_[size_t(j)];
                who = j;
            }
        }
        if (best < kInf) {
            v[n] = best;
            r[n] = st.rho[k];
            src[n] = who;
            ++n;
        }
    }
    double fallback = kInf;
    int32_t fallback_src = -1;
    if (border_band_[size_t(i)]) {
        const Tensor2& H = seed_metric_[size_t(i)];
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                int nx = x + dx, ny = y + dy;
                if ((!dx && !dy) || nx < 0 || ny < 0 || nx >= w_ || ny >= h_) continue;
                int32_t j = ny * w_ + nx;
                double d = U_[size_t(j)] + pixel_ * std::sqrt(H.xx * dx * dx + 2 * H.xy * dx * dy + H.yy * dy * dy);
                if (d < fallback) {
                    fallback = d;
                    fallback_src = j;
                }
            }
    }
    if (n == 0) {
        if (fallback_src >= 0) label = label_[size_t(fallback_src)];
        return fallback;
    }
    // Sort the active terms by value (at most 3).
    for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b)
            if (v[b] < v[a] || (v[b] == v[a] && src[b] < src[a])) {
                std::swap(v[a], v[b]);
                std::swap(r[a], r[b]);
                std::swap(src[a], src[b]);
            }
    label = label_[size_t(src[0])];
    const double h2 = pixel_ * pixel_;
    double A = 0, B = 0, C = -h2, u = kInf;
    for (int k = 0; k < n; ++k) {
        A += r[k];
        B += r[k] * v[k];
        C += r[k] * v[k] * v[k];
        double disc = B * B - A * C;
        u = (B + std::sqrt(std::max(disc, 0.0))) / A;
        if (k + 1 == n || u <= v[k + 1]) break;
    }
    if (fallback < u) {
        label = label_[size_t(fallback_src)];
        return fallback;
    }
    return u;
}

void GeodesicEngine::undo_last_wave() {
    // Newest first, so each pixel ends with the value it had before the wave.
    // last_wave() then lists the restored pixels.
    wave_pixels_.clear();
    for (size_t k = undo_.size(); k-- > 0;) {
        U_[size_t(undo_[k].pixel)] = undo_[k].U;
        label_[size_t(undo_[k].pixel)] = undo_[k].label;
        wave_pixels_.push_back(undo_[k].pixel);
    }
    undo_.clear();
}

void GeodesicEngine::add_seeds(const std::vector<int32_t>& pixels, const std::vector<int32_t>& labels) {
    ++wave_;
    wave_pixels_.clear();
    undo_.clear();
    using Item = std::pair<double, int32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
    for (size_t s = 0; s < pixels.size(); ++s) {
        const int32_t p = pixels[s];
        const int sx = p % w_, sy = p / w_;
        const Tensor2& H = seed_metric_[size_t(p)];
        for (int dy = -kSeedRadius; dy <= kSeedRadius; ++dy)
            for (int dx = -kSeedRadius; dx <= kSeedRadius; ++dx) {
                int x = sx + dx, y = sy + dy;
                if (x < 0 || y < 0 || x >= w_ || y >= h_) continue;
                double q = H.xx * dx * dx + 2 * H.xy * dx * dy + H.yy * dy * dy;
                double d = pixel_ * std::sqrt(std::max(q, 0.0));
                int32_t j = y * w_ + x;
                if (d < U_[size_t(j)]) {
                    if (record_undo_) undo_.push_back({j, label_[size_t(j)], U_[size_t(j)]});
                    U_[size_t(j)] = d;
                    label_[size_t(j)] = labels[s];
                    heap.push({d, j});
                }
            }
    }
    while (!heap.empty()) {
        auto [val, y] = heap.top();
        heap.pop();
        if (val != U_[size_t(y)] || done_[size_t(y)] == wave_) continue;
        done_[size_t(y)] = wave_;
        wave_pixels_.push_back(y);
        for (int32_t e = rev_start_[size_t(y)]; e < rev_start_[size_t(y) + 1]; ++e) {
            const int32_t x = rev_[size_t(e)];
            if (done_[size_t(x)] == wave_) continue;
            int32_t lab = -1;
            ++solves_;
            double u = solve(x, lab);
            if (u < U_[size_t(x)]) {
                if (record_undo_) undo_.push_back({x, label_[size_t(x)], U_[size_t(x)]});
                U_[size_t(x)] = u;
                label_[size_t(x)] = lab;
                heap.push({u, x});
            }
        }
    }
}

}  // namespace gtri
