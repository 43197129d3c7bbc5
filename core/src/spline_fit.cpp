#include "spline_fit.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include "raster.h"

namespace gtri {

bool fit_spline(const TriMesh& mesh, int w, int h, const std::vector<const float*>& planes,
                std::vector<std::vector<double>>& coefficients, Eigen::SparseMatrix<double>* gram) {
    return fit_spline(mesh, build_wedges(mesh, {}), w, h, planes, coefficients, gram);
}

bool fit_spline(const TriMesh& mesh, const Wedges& wedges, int w, int h, const std::vector<const float*>& planes,
                std::vector<std::vector<double>>& coefficients, Eigen::SparseMatrix<double>* gram) {
    return fit_spline(mesh, wedges, spline_sums(mesh, w, planes), w, h, planes, coefficients, gram);
}

SplineSums spline_sums(const TriMesh& mesh, int w, const std::vector<const float*>& planes, int threads) {
    SplineSums S;
    const int nc = int(planes.size());
    S.channels = nc;
    S.M.resize(mesh.tris.size());
    S.L.assign(mesh.tris.size() * 3 * size_t(nc), 0.0);
    for_each_triangle_run(mesh, threads, [&](size_t first, size_t last) {
        for (size_t t = first; t < last; ++t) {
            double M[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
            double* L = S.L.data() + t * 3 * size_t(nc);
            raster_triangle(mesh, int(t), w, [&](size_t p, double b0, double b1, double b2) {
                const double b[3] = {b0, b1, b2};
                for (int i = 0; i < 3; ++i) {
                    for (int j = i; j < 3; ++j) M[i][j] += b[i] * b[j];
                    for (int c = 0; c < nc; ++c) L[i * nc + c] += b[i] * planes[size_t(c)][p];
                }
            });
            S.M[t] = {M[0][0], M[0][1], M[0][2], M[1][1], M[1][2], M[2][2]};
        }
    });
    return S;
}

bool fit_spline(const TriMesh& mesh, const Wedges& wedges, const SplineSums& sums, int w, int /*h*/,
                const std::vector<const float*>& planes, std::vector<std::vector<double>>& coefficients,
                Eigen::SparseMatrix<double>* gram) {
    const int nv = wedges.unknowns;
    const int nc = int(planes.size());
    if (sums.channels != nc || sums.M.size() != mesh.tris.size()) return false;
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(mesh.tris.size() * 9);
    Eigen::MatrixXd F = Eigen::MatrixXd::Zero(nv, nc);
    // Upper triangle of the symmetric 3 x 3 block, row by row.
    static constexpr int kAt[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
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
    for (int i = 0; i < int(mesh.vertices.size()); ++i) {
        size_t p = size_t(mesh.vertices[size_t(i)][1]) * size_t(w) + size_t(mesh.vertices[size_t(i)][0]);
        trip.emplace_back(i, i, 1.0);
        for (int c = 0; c < nc; ++c) F(i, c) += planes[size_t(c)][p];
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
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(Phi);
    if (solver.info() != Eigen::Success) return false;
    Eigen::MatrixXd a = solver.solve(F);
    if (solver.info() != Eigen::Success) return false;
    coefficients.assign(size_t(nc), std::vector<double>(size_t(nv)));
    for (int c = 0; c < nc; ++c)
        for (int i = 0; i < nv; ++i) coefficients[size_t(c)][size_t(i)] = a(i, c);
    if (gram) *gram = std::move(Phi);
    return true;
}

}  // namespace gtri
