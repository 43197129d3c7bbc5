#include "enc/spline_fit.h"

#include <algorithm>

#include <Eigen/Sparse>

#include "enc/plane_moments.h"
#include "common/raster.h"
#include "enc/spd_solver.h"

namespace gtri {

bool fit_spline(const TriMesh& mesh, int w, int h, const std::vector<const float*>& planes,
                std::vector<std::vector<double>>& coefficients, Eigen::SparseMatrix<double>* gram) {
    return fit_spline(mesh, build_wedges(mesh, {}), w, h, planes, coefficients, gram);
}

bool fit_spline(const TriMesh& mesh, const Wedges& wedges, int w, int h, const std::vector<const float*>& planes,
                std::vector<std::vector<double>>& coefficients, Eigen::SparseMatrix<double>* gram) {
    return fit_spline(mesh, wedges, spline_sums(mesh, PlaneMoments(planes, w, h)), w, h, planes, coefficients, gram);
}

namespace {
// Entry (i, j) of a triangle's symmetric 3 x 3 Gram block in SplineSums::M
// (its upper triangle, row by row).
constexpr int kAt[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};

template <bool kSquares>
SplineSums spline_sums_impl(const TriMesh& mesh, const PlaneMoments& moments, int threads, int scale) {
    SplineSums S;
    const int nc = int(moments.channels());
    const int w = moments.width();
    S.channels = nc;
    S.M.resize(mesh.tris.size());
    S.L.assign(mesh.tris.size() * 3 * size_t(nc), 0.0);
    if (kSquares) S.F2.assign(mesh.tris.size() * size_t(nc), 0.0);
    for_each_triangle_run(mesh, threads, [&](size_t first, size_t last) {
        for (size_t t = first; t < last; ++t) {
            // Along a run the weights are affine in the pixel's position k:
            // b_i = beta_i + delta_i k (b2 = 1 - b0 - b1). The Gram block then
            // has a closed form in n, sum k and sum k^2, and the data terms
            // need only sum f and sum k f per channel: the row prefix sums'.
            double s00 = 0, s01 = 0, s11 = 0, s0 = 0, s1 = 0, count = 0;
            double* L = S.L.data() + t * 3 * size_t(nc);
            double* F2 = kSquares ? S.F2.data() + t * size_t(nc) : nullptr;
            raster_triangle_runs(mesh, int(t), w, [&](size_t p, int n, double e0, double e1, double a0, double a1,
                                                      double inv) {
                const double b0 = e0 * inv, b1 = e1 * inv, d0 = a0 * inv, d1 = a1 * inv;
                const double N = double(n), K1 = run_k1(N), K2 = run_k2(N);
                s00 += b0 * b0 * N + 2.0 * b0 * d0 * K1 + d0 * d0 * K2;
                s01 += b0 * b1 * N + (b0 * d1 + b1 * d0) * K1 + d0 * d1 * K2;
                s11 += b1 * b1 * N + 2.0 * b1 * d1 * K1 + d1 * d1 * K2;
                s0 += b0 * N + d0 * K1;
                s1 += b1 * N + d1 * K1;
                count += N;
                const size_t y = p / size_t(w);
                const int x0 = int(p - y * size_t(w));
                for (int c = 0; c < nc; ++c) {
                    const PlaneMoments::Run r = moments.run(size_t(c), int(y), x0, n);
                    L[0 * nc + c] += b0 * r.f + d0 * r.kf;
                    L[1 * nc + c] += b1 * r.f + d1 * r.kf;
                    L[2 * nc + c] += r.f;  // minus the other two, below
                    if (kSquares) F2[c] += r.ff;
                }
            }, scale);
            for (int c = 0; c < nc; ++c) L[2 * nc + c] -= L[0 * nc + c] + L[1 * nc + c];
            const double s2 = count - s0 - s1;
            const double s02 = s0 - s00 - s01, s12 = s1 - s01 - s11;
            S.M[t] = {s00, s01, s02, s11, s12, s2 - s02 - s12};
        }
    }, scale);
    return S;
}
}  // namespace

SplineSums spline_sums(const TriMesh& mesh, const PlaneMoments& moments, int threads, bool squares, int scale) {
    return squares ? spline_sums_impl<true>(mesh, moments, threads, scale)
                   : spline_sums_impl<false>(mesh, moments, threads, scale);
}

bool carry_sums(const TriMesh& from, const SplineSums& sums, const TriMesh& to, SplineSums& out) {
    if (from.tris.size() != to.tris.size() || sums.M.size() != from.tris.size()) return false;
    // Both triangle lists by their sorted corners, matched by a merge.
    using Key = std::array<int32_t, 4>;  // sorted corners, index
    auto keys = [](const TriMesh& m) {
        std::vector<Key> k(m.tris.size());
        for (size_t t = 0; t < k.size(); ++t) {
            std::array<int32_t, 3> v = m.tris[t];
            std::sort(v.begin(), v.end());
            k[t] = {v[0], v[1], v[2], int32_t(t)};
        }
        std::sort(k.begin(), k.end());
        return k;
    };
    const std::vector<Key> a = keys(from), b = keys(to);
    const int nc = sums.channels;
    out.channels = nc;
    out.M.resize(to.tris.size());
    out.L.assign(to.tris.size() * 3 * size_t(nc), 0.0);
    out.F2.assign(sums.F2.empty() ? 0 : to.tris.size() * size_t(nc), 0.0);
    for (size_t i = 0; i < a.size(); ++i) {
        if (a[i][0] != b[i][0] || a[i][1] != b[i][1] || a[i][2] != b[i][2]) return false;
        const size_t f = size_t(a[i][3]), t = size_t(b[i][3]);
        // Corner k of `to`'s triangle is corner (k + r) % 3 of `from`'s.
        int r = 0;
        while (r < 3 && from.tris[f][size_t(r)] != to.tris[t][0]) ++r;
        if (r == 3 || from.tris[f][size_t((r + 1) % 3)] != to.tris[t][1]) return false;
        const auto& M = sums.M[f];
        auto& N = out.M[t];
        for (int p = 0; p < 3; ++p)
            for (int q = p; q < 3; ++q) N[size_t(kAt[p][q])] = M[size_t(kAt[(p + r) % 3][(q + r) % 3])];
        for (int k = 0; k < 3; ++k)
            for (int c = 0; c < nc; ++c)
                out.L[(t * 3 + size_t(k)) * size_t(nc) + size_t(c)] =
                    sums.L[(f * 3 + size_t((k + r) % 3)) * size_t(nc) + size_t(c)];
        for (int c = 0; c < nc && !sums.F2.empty(); ++c)
            out.F2[t * size_t(nc) + size_t(c)] = sums.F2[f * size_t(nc) + size_t(c)];
    }
    return true;
}

double triangle_sse(const SplineSums& sums, size_t t, const std::array<int32_t, 3>& corner,
                    const std::vector<std::vector<double>>& coefficients) {
    const int nc = sums.channels;
    const auto& M = sums.M[t];
    const double* L = sums.L.data() + t * 3 * size_t(nc);
    double sse = 0;
    for (int c = 0; c < nc; ++c) {
        const auto& a = coefficients[size_t(c)];
        const double a0 = a[size_t(corner[0])], a1 = a[size_t(corner[1])], a2 = a[size_t(corner[2])];
        // sum (f - s)^2 = sum f^2 - 2 a.L + a^T M a
        const double quad = M[0] * a0 * a0 + M[3] * a1 * a1 + M[5] * a2 * a2 +
                            2.0 * (M[1] * a0 * a1 + M[2] * a0 * a2 + M[4] * a1 * a2);
        const double lin = a0 * L[0 * nc + c] + a1 * L[1 * nc + c] + a2 * L[2 * nc + c];
        sse += sums.F2[t * size_t(nc) + size_t(c)] - 2.0 * lin + quad;
    }
    return std::max(sse, 0.0);
}

bool fit_spline(const TriMesh& mesh, const Wedges& wedges, const SplineSums& sums, int w, int /*h*/,
                const std::vector<const float*>& planes, std::vector<std::vector<double>>& coefficients,
                Eigen::SparseMatrix<double>* gram, int scale, const RowSwap* swap, double* explained) {
    const int nv = wedges.unknowns;
    const int nc = int(planes.size());
    if (sums.channels != nc || sums.M.size() != mesh.tris.size()) return false;
    std::vector<Eigen::Triplet<double>> trip;
    // (All of them: the reallocation for the last few copied the whole list
    // into freshly faulted pages each fit; camera 4096² at effort 1 took
    // 45.2 s in process with the reallocation, 36.7 s without.)
    const size_t extra_wedges = size_t(nv) - std::min(size_t(nv), mesh.vertices.size());
    trip.reserve(mesh.tris.size() * 9 + mesh.vertices.size() + size_t(nv) + 4 * extra_wedges);
    Eigen::MatrixXd F = Eigen::MatrixXd::Zero(nv, nc);
    for (size_t t = 0; t < mesh.tris.size(); ++t) {
        const auto& M = sums.M[t];
        const double* L = sums.L.data() + t * 3 * size_t(nc);
        const auto& T = wedges.corner[t];
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                const double v = M[size_t(kAt[i][j])];
                if (v != 0.0) trip.emplace_back(T[i], T[j], v);
            }
            for (int c = 0; c < nc; ++c) F(T[i], c) += L[i * nc + c];
        }
    }
    // Each vertex pixel: its own hat function is 1 there, the others 0.
    // (A vertex off the pixel centres has none: its pixel is rastered.)
    for (int i = 0; i < int(mesh.vertices.size()); ++i) {
        const Point& v = mesh.vertices[size_t(i)];
        if (!on_pixel_centre(v, scale)) continue;
        size_t p = size_t(v[1] / scale) * size_t(w) + size_t(v[0] / scale);
        trip.emplace_back(i, i, 1.0);
        for (int c = 0; c < nc; ++c) F(i, c) += planes[size_t(c)][p];
    }
    // Swapped pixels: their point rows out, their own rows in.
    if (swap && swap->with && swap->without) {
        for (int side = 0; side < 2; ++side) {
            const PixelRows& r = side == 0 ? *swap->without : *swap->with;
            const double sign = side == 0 ? -1.0 : 1.0;
            for (size_t k = 0; k < r.pixel.size(); ++k) {
                for (uint32_t i = r.start[k]; i < r.start[k + 1]; ++i) {
                    for (uint32_t j = r.start[k]; j < r.start[k + 1]; ++j)
                        trip.emplace_back(r.unknown[i], r.unknown[j], sign * r.weight[i] * r.weight[j]);
                    for (int c = 0; c < nc; ++c)
                        F(r.unknown[i], c) += sign * r.weight[i] * double(planes[size_t(c)][r.pixel[k]]);
                }
            }
        }
    }
    // A whisper of ridge keeps the factorisation safe on vertices whose hat
    // function only touches their own pixel.
    for (int i = 0; i < nv; ++i) trip.emplace_back(i, i, 1e-9);
    // Extra wedges lean on their vertex's primary value, just enough to
    // decide the value of a wedge no pixel sees.
    constexpr double kTie = 1e-6;
    for (int u = int(mesh.vertices.size()); u < nv; ++u) {
        const int v = wedges.vertex_of[size_t(u)];
        trip.emplace_back(u, u, kTie);
        trip.emplace_back(v, v, kTie);
        trip.emplace_back(u, v, -kTie);
        trip.emplace_back(v, u, -kTie);
    }
    Eigen::SparseMatrix<double> Phi(nv, nv);
    Phi.setFromTriplets(trip.begin(), trip.end());
    // Conjugate gradients, Jacobi-preconditioned: a diagonally scaled P1
    // mass matrix has a condition number bounded whatever the mesh (Wathen
    // 1987), so 17-20 iterations reach 1e-10 at any size (130-160 with
    // pixel-less wedges) where a factorisation's ordering and fill grow
    // faster than the vertex count. A factorisation if it stalls, or at
    // once for more than four channels (spd_solver.h).
    SpdSolver solver(Phi, 1e-10, 500, nc);
    Eigen::MatrixXd a(nv, nc);
    for (int c = 0; c < nc; ++c) {
        Eigen::VectorXd x;
        if (!solver.solve(F.col(c), x)) return false;
        a.col(c) = x;
    }
    if (explained) {
        *explained = 0;
        for (int c = 0; c < nc; ++c) *explained += a.col(c).dot(F.col(c));
    }
    coefficients.assign(size_t(nc), std::vector<double>(size_t(nv)));
    for (int c = 0; c < nc; ++c)
        for (int i = 0; i < nv; ++i) coefficients[size_t(c)][size_t(i)] = a(i, c);
    if (gram) *gram = std::move(Phi);
    return true;
}

}  // namespace gtri

namespace gtri {

bool refit_with_swap(const Eigen::SparseMatrix<double>& gram, const std::vector<std::vector<double>>& coefficients,
                     const RowSwap& swap, const std::vector<const float*>& planes,
                     std::vector<std::vector<double>>& out, Eigen::SparseMatrix<double>& out_gram, double& gain) {
    const int nv = int(gram.rows());
    const int nc = int(planes.size());
    if (!swap.with || !swap.without || int(coefficients.size()) != nc) return false;
    Eigen::MatrixXd A(nv, nc);
    for (int c = 0; c < nc; ++c) {
        if (int(coefficients[size_t(c)].size()) != nv) return false;
        for (int i = 0; i < nv; ++i) A(i, c) = coefficients[size_t(c)][size_t(i)];
    }
    Eigen::MatrixXd F = gram * A;
    double before = 0;
    for (int c = 0; c < nc; ++c) before += A.col(c).dot(F.col(c));
    std::vector<Eigen::Triplet<double>> trip;
    size_t entries = 0;
    for (const PixelRows* r : {swap.without, swap.with})
        for (size_t k = 0; k < r->pixel.size(); ++k) entries += size_t(r->start[k + 1] - r->start[k]) * (r->start[k + 1] - r->start[k]);
    trip.reserve(entries);
    for (int side = 0; side < 2; ++side) {
        const PixelRows& r = side == 0 ? *swap.without : *swap.with;
        const double sign = side == 0 ? -1.0 : 1.0;
        for (size_t k = 0; k < r.pixel.size(); ++k)
            for (uint32_t i = r.start[k]; i < r.start[k + 1]; ++i) {
                for (uint32_t j = r.start[k]; j < r.start[k + 1]; ++j)
                    trip.emplace_back(r.unknown[i], r.unknown[j], sign * r.weight[i] * r.weight[j]);
                for (int c = 0; c < nc; ++c)
                    F(r.unknown[i], c) += sign * r.weight[i] * double(planes[size_t(c)][r.pixel[k]]);
            }
    }
    Eigen::SparseMatrix<double> delta(nv, nv);
    delta.setFromTriplets(trip.begin(), trip.end());
    out_gram = gram + delta;
    out_gram.prune(0.0);
    SpdSolver solver(out_gram, 1e-10, 500, nc);
    out.assign(size_t(nc), std::vector<double>(size_t(nv)));
    double after = 0;
    for (int c = 0; c < nc; ++c) {
        // (From the fit: the swap moves few values.)
        Eigen::VectorXd x;
        const Eigen::VectorXd guess = A.col(c);
        if (!solver.solve(F.col(c), x, &guess)) return false;
        after += x.dot(F.col(c));
        for (int i = 0; i < nv; ++i) out[size_t(c)][size_t(i)] = x(i);
    }
    gain = after - before;
    return true;
}

}  // namespace gtri
