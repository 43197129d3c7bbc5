#include "geodesic/fast_marching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "geodesic/selling.h"

namespace gtri {

static constexpr double kInf = std::numeric_limits<double>::infinity();
// Pixels within this Chebyshev radius of a seed start from the exact distance
// in the seed's (locally constant) metric: the first-order scheme is least
// accurate next to the point source.
static constexpr int kSeedRadius = 2;

GeodesicEngine::GeodesicEngine(const MetricField& m) : w_(m.width), h_(m.height), pixel_(m.pixel) { build(m, nullptr); }

GeodesicEngine::GeodesicEngine(MetricField&& m) : w_(m.width), h_(m.height), pixel_(m.pixel) { build(m, &m); }

void GeodesicEngine::build(const MetricField& m, MetricField* consumed) {
    const size_t n = size_t(w_) * size_t(h_);
    stencil_.resize(n);
    seed_metric_.resize(n);
    auto inside = [&](int x, int y) { return x >= 0 && y >= 0 && x < w_ && y < h_; };
    // The reverse stencil of pixel y lists every x whose update reads U(y).
    auto for_each_read = [&](size_t i, auto&& visit) {
        const Stencil& st = stencil_[i];
        const int x = int(i % size_t(w_)), y = int(i / size_t(w_));
        for (int k = 0; k < st.n; ++k) {
            const int dx = st.dx[k], dy = st.dy[k];
            for (int sgn = -1; sgn <= 1; sgn += 2)
                if (inside(x + sgn * dx, y + sgn * dy)) visit(size_t(int64_t(i) + sgn * (int64_t(dy) * w_ + dx)));
        }
        if (st.border)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    if ((dx || dy) && inside(x + dx, y + dy)) visit(size_t(y + dy) * size_t(w_) + size_t(x + dx));
    };
    for (size_t i = 0; i < n; ++i) {
        const Tensor2& H = m.H[i];
        seed_metric_[i] = {float(H.xx), float(H.xy), float(H.yy)};
        double det = H.xx * H.yy - H.xy * H.xy;
        SellingStencil s;
        Tensor2 D{H.yy / det, -H.xy / det, H.xx / det};
        bool ok = det > 0 && selling_decompose(D, s);
        for (int k = 0; ok && k < 3; ++k)
            ok = std::abs(s.offset[size_t(k)][0]) <= 127 && std::abs(s.offset[size_t(k)][1]) <= 127;
        if (!ok) {
            // Not positive definite or absurdly anisotropic (cannot come from
            // make_metric): fall back to an isotropic stencil of the trace.
            double r = 2.0 / std::max(H.xx + H.yy, 1e-300);
            s.offset = {{{1, 0}, {0, 1}, {1, -1}}};
            s.weight = {r, r, 0.0};
        }
        Stencil& st = stencil_[i];
        st.n = 0;
        st.border = 0;
        const int x = int(i % size_t(w_)), y = int(i / size_t(w_));
        for (int k = 0; k < 3; ++k) {
            const int dx = s.offset[size_t(k)][0], dy = s.offset[size_t(k)][1];
            const double rho = s.weight[size_t(k)];
            if (!(rho > 0)) continue;
            const int a = st.n;
            st.dx[a] = int8_t(dx);
            st.dy[a] = int8_t(dy);
            st.rho[a] = float(rho);
            st.n = uint8_t(a + 1);
            max_offset_ = std::max({max_offset_, std::abs(dx), std::abs(dy)});
            if (!inside(x + dx, y + dy) || !inside(x - dx, y - dy)) st.border = 1;
        }
        // A pixel whose stencil leaves the grid also takes the 8-neighbour
        // Dijkstra bound, so no pixel is unreachable.
        if (st.n == 0) st.border = 1;
        // Reverse stencil sizes, counted in rev_begin (zero from resize();
        // the loop above leaves it alone).
        for_each_read(i, [&](size_t j) { ++stencil_[j].rev_begin; });
    }
    // The stencils hold all the scheme needs: a metric handed over goes now,
    // before the reverse stencils and the distances take their memory.
    if (consumed) std::vector<Tensor2>().swap(consumed->H);
    // Counts to starts; the fill then uses rev_begin as each list's write
    // cursor, leaving it at the list's end, and a shift by one gives the
    // starts back.
    int64_t total = 0;
    for (size_t i = 0; i < n; ++i) {
        const int64_t c = stencil_[i].rev_begin;
        stencil_[i].rev_begin = int32_t(std::min<int64_t>(total, INT32_MAX));
        total += c;
    }
    if (total > int64_t(INT32_MAX)) throw std::length_error("fast marching: grid too large");
    rev_.resize(size_t(total));
    for (size_t i = 0; i < n; ++i)
        for_each_read(i, [&](size_t j) {
            const int64_t dx = int64_t(i % size_t(w_)) - int64_t(j % size_t(w_));
            const int64_t dy = int64_t(i / size_t(w_)) - int64_t(j / size_t(w_));
            rev_[size_t(stencil_[j].rev_begin++)] = {int8_t(dx), int8_t(dy)};
        });
    for (size_t i = n; i-- > 1;) stencil_[i].rev_begin = stencil_[i - 1].rev_begin;
    if (n > 0) stencil_[0].rev_begin = 0;
    clear();
}

void GeodesicEngine::clear() {
    const size_t n = size_t(w_) * size_t(h_);
    U_.assign(n, kInf);
    label_.assign(n, -1);
    done_.assign((n + 63) / 64, 0);
    wave_pixels_.clear();
}

void GeodesicEngine::release_scratch() {
    heap_ = RadixHeap();
    std::vector<int32_t>().swap(wave_pixels_);
    std::vector<Undo>().swap(undo_);
}

// The Selling scheme's update from the active terms (value v, weight r),
// sorted by value: the root of sum_k r_k (u - v_k)^2 = h^2 over the largest
// prefix of terms all below u.
static inline double selling_update(int n, double* v, double* r, int32_t* src, double h2, int32_t& first) {
    for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b)
            if (v[b] < v[a] || (v[b] == v[a] && src[b] < src[a])) {
                std::swap(v[a], v[b]);
                std::swap(r[a], r[b]);
                std::swap(src[a], src[b]);
            }
    first = src[0];
    double A = 0, B = 0, C = -h2, u = kInf;
    for (int k = 0; k < n; ++k) {
        A += r[k];
        B += r[k] * v[k];
        C += r[k] * v[k] * v[k];
        double disc = B * B - A * C;
        u = (B + std::sqrt(std::max(disc, 0.0))) / A;
        if (k + 1 == n || u <= v[k + 1]) break;
    }
    return u;
}

// Interior pixels: every offset stays in the grid, no bounds checks.
double GeodesicEngine::solve(int32_t i, int32_t& label) const {
    const Stencil& st = stencil_[size_t(i)];
    if (st.border) return solve_border(i, label);
    double v[3], r[3];
    int32_t src[3];
    int n = 0;
    for (int k = 0; k < st.n; ++k) {
        const int32_t off = st.dy[k] * w_ + st.dx[k];
        const int32_t a = i + off, b = i - off;
        const double ua = U_[size_t(a)], ub = U_[size_t(b)];
        const bool pick_a = ua < ub || (ua == ub && a < b);
        const double best = pick_a ? ua : ub;
        if (best < kInf) {
            v[n] = best;
            r[n] = st.rho[k];
            src[n] = pick_a ? a : b;
            ++n;
        }
    }
    if (n == 0) return kInf;
    int32_t first;
    double u = selling_update(n, v, r, src, pixel_ * pixel_, first);
    label = label_[size_t(first)];
    return u;
}

double GeodesicEngine::solve_border(int32_t i, int32_t& label) const {
    const Stencil& st = stencil_[size_t(i)];
    const int x = i % w_, y = i / w_;
    double v[3], r[3];
    int32_t src[3];
    int n = 0;
    for (int k = 0; k < st.n; ++k) {
        const int dx = st.dx[k], dy = st.dy[k];
        double best = kInf;
        int32_t who = -1;
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            int nx = x + sgn * dx, ny = y + sgn * dy;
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
    const MetricSample& H = seed_metric_[size_t(i)];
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
    double u = kInf;
    if (n > 0) {
        int32_t first;
        u = selling_update(n, v, r, src, pixel_ * pixel_, first);
        label = label_[size_t(first)];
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
    wave_pixels_.clear();
    undo_.clear();
    RadixHeap& heap = heap_;
    heap.clear();
    for (size_t s = 0; s < pixels.size(); ++s) {
        const int32_t p = pixels[s];
        const int sx = p % w_, sy = p / w_;
        const MetricSample& H = seed_metric_[size_t(p)];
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
                    heap.push(d, j);
                }
            }
    }
    while (!heap.empty()) {
        // A pixel's first pop carries its smallest key, its current U; later
        // pops of it are stale entries.
        const int32_t y = heap.pop().second;
        if (done(y)) continue;
        done_[size_t(y) >> 6] |= uint64_t(1) << (y & 63);
        wave_pixels_.push_back(y);
        // An update that reads U(y) lands strictly above it (the scheme's
        // root exceeds every value it uses), and one that does not read it
        // is unchanged: a neighbour already at or below U(y) keeps its value.
        // Those are the pixels of other cells along the wave's edge.
        const double uy = U_[size_t(y)];
        for (int32_t e = stencil_[size_t(y)].rev_begin, end = rev_end(y); e < end; ++e) {
            const int32_t x = y + rev_[size_t(e)].dy * w_ + rev_[size_t(e)].dx;
            if (done(x) || U_[size_t(x)] <= uy) continue;
            int32_t lab = -1;
            ++solves_;
            double u = solve(x, lab);
            if (u < U_[size_t(x)]) {
                if (record_undo_) undo_.push_back({x, label_[size_t(x)], U_[size_t(x)]});
                U_[size_t(x)] = u;
                label_[size_t(x)] = lab;
                heap.push(u, x);
            }
        }
    }
    for (int32_t p : wave_pixels_) done_[size_t(p) >> 6] &= ~(uint64_t(1) << (p & 63));
}

}  // namespace gtri
