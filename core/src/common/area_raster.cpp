#include "common/area_raster.h"

#include <algorithm>
#include <cmath>

#include "common/parallel.h"

namespace gtri {

namespace {

// A convex polygon of at most 3 + 4 corners (a triangle clipped by a box).
struct Polygon {
    double u[8], v[8];
    int n = 0;
};

// The part of `in` on the kept side of the line `axis` = bound (axis 0: u,
// 1: v; keep_above: coordinate >= bound). Points cut exactly onto the line
// get the bound itself, so later tests against it are exact.
void clip(const Polygon& in, int axis, double bound, bool keep_above, Polygon& out) {
    out.n = 0;
    if (in.n == 0) return;
    auto coord = [&](int k) { return axis == 0 ? in.u[k] : in.v[k]; };
    auto inside = [&](int k) { return keep_above ? coord(k) >= bound : coord(k) <= bound; };
    for (int k = 0; k < in.n; ++k) {
        const int l = (k + 1) % in.n;
        const bool ik = inside(k), il = inside(l);
        if (ik) {
            out.u[out.n] = in.u[k];
            out.v[out.n] = in.v[k];
            ++out.n;
        }
        if (ik != il) {
            const double t = (bound - coord(k)) / (coord(l) - coord(k));
            if (axis == 0) {
                out.u[out.n] = bound;
                out.v[out.n] = in.v[k] + t * (in.v[l] - in.v[k]);
            } else {
                out.u[out.n] = in.u[k] + t * (in.u[l] - in.u[k]);
                out.v[out.n] = bound;
            }
            ++out.n;
        }
    }
}

// Area (positive for counter-clockwise in u right, v down, as the mesh's
// triangles) and centroid of a polygon.
void area_centroid(const Polygon& p, double& area, double& cu, double& cv) {
    double a = 0, su = 0, sv = 0;
    for (int k = 0; k < p.n; ++k) {
        const int l = (k + 1) % p.n;
        const double cross = p.u[k] * p.v[l] - p.u[l] * p.v[k];
        a += cross;
        su += (p.u[k] + p.u[l]) * cross;
        sv += (p.v[k] + p.v[l]) * cross;
    }
    area = 0.5 * a;
    if (a != 0) {
        cu = su / (3.0 * a);
        cv = sv / (3.0 * a);
    } else {
        cu = p.n ? p.u[0] : 0.0;
        cv = p.n ? p.v[0] : 0.0;
    }
    area = std::fabs(area);
}

void clip_box(const Polygon& tri, double u0, double u1, double v0, double v1, Polygon& out) {
    Polygon a, b;
    clip(tri, 1, v0, true, a);
    clip(a, 1, v1, false, b);
    clip(b, 0, u0, true, a);
    clip(a, 0, u1, false, out);
}

// Coefficients (g0, gu, gv) of the linear function with values f at the
// corners u, v: f(u, v) = g0 + gu u + gv v. False for a degenerate triangle.
bool linear_coefficients(const double* u, const double* v, const double* f, double g[3]) {
    const double d = (u[1] - u[0]) * (v[2] - v[0]) - (u[2] - u[0]) * (v[1] - v[0]);
    if (d == 0) return false;
    g[1] = ((f[1] - f[0]) * (v[2] - v[0]) - (f[2] - f[0]) * (v[1] - v[0])) / d;
    g[2] = ((u[1] - u[0]) * (f[2] - f[0]) - (u[2] - u[0]) * (f[1] - f[0])) / d;
    g[0] = f[0] - g[1] * u[0] - g[2] * v[0];
    return true;
}

}  // namespace

void clipped_triangle_integral(const double* u, const double* v, const double* f, double u0, double u1, double v0,
                               double v1, double& area, double& integral) {
    Polygon tri, piece;
    tri.n = 3;
    for (int k = 0; k < 3; ++k) {
        tri.u[k] = u[k];
        tri.v[k] = v[k];
    }
    clip_box(tri, u0, u1, v0, v1, piece);
    double cu = 0, cv = 0;
    area = 0;
    integral = 0;
    if (piece.n < 3) return;
    area_centroid(piece, area, cu, cv);
    double g[3];
    if (linear_coefficients(u, v, f, g)) integral = area * (g[0] + g[1] * cu + g[2] * cv);
}

AreaAccumulator::AreaAccumulator(const AreaGrid& grid, int channels, float* planes)
    : grid_(grid), channels_(channels), planes_(planes) {
    const size_t n = size_t(grid.out_w) * size_t(grid.out_h);
    std::fill(planes, planes + n * size_t(channels), 0.0f);
    coverage_.assign(n, 0.0f);
    kx_ = double(grid.out_w) / double(grid.src_w);
    ky_ = double(grid.out_h) / double(grid.src_h);
}

void AreaAccumulator::add_cell(int i, int j, double area, double cu, double cv, const double* g) {
    const size_t n = size_t(grid_.out_w) * size_t(grid_.out_h);
    const size_t cell = size_t(j) * size_t(grid_.out_w) + size_t(i);
    coverage_[cell] += float(area);
    for (int c = 0; c < channels_; ++c) {
        const double* gc = g + 3 * c;
        planes_[size_t(c) * n + cell] += float(area * (gc[0] + gc[1] * cu + gc[2] * cv));
    }
}

void AreaAccumulator::add_mesh(const TriMesh& m, const std::vector<std::array<int32_t, 3>>& corner,
                               const std::vector<const float*>& values, int threads) {
    const int W = grid_.out_w, H = grid_.out_h;
    // Vertex positions in output pixel units.
    std::vector<double> U(m.vertices.size()), V(m.vertices.size());
    for (size_t k = 0; k < m.vertices.size(); ++k) {
        U[k] = (double(m.vertices[k][0]) / grid_.scale + 0.5) * kx_;
        V[k] = (double(m.vertices[k][1]) / grid_.scale + 0.5) * ky_;
    }
    // Bands of rows: each job sums every triangle into its own rows only.
    const int bands = std::max(1, std::min(H, 4 * std::max(1, threads)));
    parallel_jobs(size_t(bands), size_t(std::max(1, threads)), [&](size_t band) {
        const int r0 = int(int64_t(H) * int64_t(band) / bands), r1 = int(int64_t(H) * int64_t(band + 1) / bands);
        std::vector<double> g(size_t(3 * channels_));
        Polygon tri, strip, piece, tmp;
        for (size_t t = 0; t < m.tris.size(); ++t) {
            const auto& T = m.tris[t];
            double u[3], v[3];
            for (int k = 0; k < 3; ++k) {
                u[k] = U[size_t(T[size_t(k)])];
                v[k] = V[size_t(T[size_t(k)])];
            }
            const double vmin = std::min({v[0], v[1], v[2]}), vmax = std::max({v[0], v[1], v[2]});
            const int j0 = std::max(r0, int(std::floor(vmin))), j1 = std::min(r1 - 1, int(std::floor(vmax)));
            if (j0 > j1) continue;
            bool degenerate = false;
            for (int c = 0; c < channels_; ++c) {
                double f[3];
                for (int k = 0; k < 3; ++k) f[k] = double(values[size_t(c)][size_t(corner[t][size_t(k)])]);
                if (!linear_coefficients(u, v, f, g.data() + 3 * c)) degenerate = true;
            }
            if (degenerate) continue;
            tri.n = 3;
            for (int k = 0; k < 3; ++k) {
                tri.u[k] = u[k];
                tri.v[k] = v[k];
            }
            const double umin = std::min({u[0], u[1], u[2]}), umax = std::max({u[0], u[1], u[2]});
            const int i_lo = std::max(0, int(std::floor(umin))), i_hi = std::min(W - 1, int(std::floor(umax)));
            if (i_lo == i_hi && j0 == j1 && vmin >= j0 && vmax <= j0 + 1) {
                // The whole triangle in one output pixel (the common case
                // at small sizes): its area times its corners' mean.
                double area, cu, cv;
                area_centroid(tri, area, cu, cv);
                add_cell(i_lo, j0, area, cu, cv, g.data());
                continue;
            }
            for (int j = j0; j <= j1; ++j) {
                clip(tri, 1, double(j), true, tmp);
                clip(tmp, 1, double(j + 1), false, strip);
                if (strip.n < 3) continue;
                double su0 = strip.u[0], su1 = strip.u[0];
                for (int k = 1; k < strip.n; ++k) {
                    su0 = std::min(su0, strip.u[k]);
                    su1 = std::max(su1, strip.u[k]);
                }
                const int i0 = std::max(0, int(std::floor(su0))), i1 = std::min(W - 1, int(std::floor(su1)));
                // Cells wholly inside the triangle: the strip's extent on
                // both of its lines covers them (a convex set holds a box
                // when it holds the box's corners).
                int full0 = i1 + 1, full1 = i1;
                if (vmin <= j && vmax >= j + 1) {
                    double a0 = 1e300, b0 = -1e300, a1 = 1e300, b1 = -1e300;
                    for (int k = 0; k < strip.n; ++k) {
                        if (strip.v[k] == double(j)) {
                            a0 = std::min(a0, strip.u[k]);
                            b0 = std::max(b0, strip.u[k]);
                        }
                        if (strip.v[k] == double(j + 1)) {
                            a1 = std::min(a1, strip.u[k]);
                            b1 = std::max(b1, strip.u[k]);
                        }
                    }
                    if (a0 <= b0 && a1 <= b1) {
                        full0 = std::max(i0, int(std::ceil(std::max(a0, a1))));
                        full1 = std::min(i1, int(std::floor(std::min(b0, b1))) - 1);
                    }
                }
                for (int i = i0; i <= i1; ++i) {
                    if (i >= full0 && i <= full1) {
                        add_cell(i, j, 1.0, i + 0.5, j + 0.5, g.data());
                        continue;
                    }
                    clip(strip, 0, double(i), true, tmp);
                    clip(tmp, 0, double(i + 1), false, piece);
                    if (piece.n < 3) continue;
                    double area, cu, cv;
                    area_centroid(piece, area, cu, cv);
                    if (area > 0) add_cell(i, j, area, cu, cv, g.data());
                }
            }
        }
    });
}

void AreaAccumulator::add_pixel_square(int x, int y, const float* delta) {
    // The square in output units, cut to the mesh's rectangle.
    const double u0 = std::max(double(x), 0.5) * kx_, u1 = std::min(double(x + 1), grid_.src_w - 0.5) * kx_;
    const double v0 = std::max(double(y), 0.5) * ky_, v1 = std::min(double(y + 1), grid_.src_h - 0.5) * ky_;
    if (!(u0 < u1 && v0 < v1)) return;
    const size_t n = size_t(grid_.out_w) * size_t(grid_.out_h);
    const int i0 = std::max(0, int(std::floor(u0))), i1 = std::min(grid_.out_w - 1, int(std::floor(u1)));
    const int j0 = std::max(0, int(std::floor(v0))), j1 = std::min(grid_.out_h - 1, int(std::floor(v1)));
    for (int j = j0; j <= j1; ++j) {
        const double h = std::min(v1, double(j + 1)) - std::max(v0, double(j));
        if (h <= 0) continue;
        for (int i = i0; i <= i1; ++i) {
            const double w = std::min(u1, double(i + 1)) - std::max(u0, double(i));
            if (w <= 0) continue;
            const size_t cell = size_t(j) * size_t(grid_.out_w) + size_t(i);
            for (int c = 0; c < channels_; ++c) planes_[size_t(c) * n + cell] += float(w * h * double(delta[c]));
        }
    }
}

void AreaAccumulator::finish() {
    const int W = grid_.out_w, H = grid_.out_h;
    const size_t n = size_t(W) * size_t(H);
    constexpr float kCovered = 1e-4f;
    std::vector<int> first(size_t(H), -1), last(size_t(H), -1);
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            const size_t cell = size_t(j) * size_t(W) + size_t(i);
            const float cov = coverage_[cell];
            if (cov < kCovered) continue;
            for (int c = 0; c < channels_; ++c) planes_[size_t(c) * n + cell] /= cov;
            if (first[size_t(j)] < 0) first[size_t(j)] = i;
            last[size_t(j)] = i;
        }
    auto copy = [&](size_t to, size_t from) {
        for (int c = 0; c < channels_; ++c) planes_[size_t(c) * n + to] = planes_[size_t(c) * n + from];
    };
    // Along rows first (covered cells of a row are contiguous: the mesh's
    // rectangle is convex), then whole rows from the nearest covered one.
    int row_first = -1, row_last = -1;
    for (int j = 0; j < H; ++j) {
        if (first[size_t(j)] < 0) continue;
        if (row_first < 0) row_first = j;
        row_last = j;
        const size_t base = size_t(j) * size_t(W);
        for (int i = 0; i < W; ++i) {
            if (coverage_[base + size_t(i)] >= kCovered) continue;
            copy(base + size_t(i), base + size_t(i < first[size_t(j)] ? first[size_t(j)] : last[size_t(j)]));
        }
    }
    if (row_first < 0) return;  // (no mesh: zeros)
    for (int j = 0; j < H; ++j) {
        if (first[size_t(j)] >= 0) continue;
        const int from = j < row_first ? row_first : row_last;
        for (int i = 0; i < W; ++i) copy(size_t(j) * size_t(W) + size_t(i), size_t(from) * size_t(W) + size_t(i));
    }
}

}  // namespace gtri
