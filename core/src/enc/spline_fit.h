// Linear-spline L2 fit on a triangulation (the paper's eq. 2): the discrete
// inner product over pixel centres, so the fit minimises the pixel MSE.
// Phi_ij = sum_p phi_i(p) phi_j(p), F_i = sum_p f(p) phi_i(p), Phi a = F.
// Phi is positive definite because every vertex sits on a pixel centre where
// its own hat function is 1 (a spline vanishing on all pixels vanishes at all
// vertices).
#pragma once
#include <array>
#include <vector>

#include <Eigen/SparseCore>

#include "common/mesh.h"
#include "enc/plane_moments.h"
#include "format/antialias.h"
#include "format/wedges.h"

namespace gtri {

// planes[c] points at a w x h plane. Returns coefficients [c][vertex].
// Returns false if the factorisation fails (should not happen on a valid mesh).
// `gram`, if given, receives Phi: the squared error of any other
// coefficients a is the fit's plus (a - a*)^T Phi (a - a*) per channel,
// which is what the quantiser (quantizer.h) minimises.
bool fit_spline(const TriMesh& mesh, int w, int h, const std::vector<const float*>& planes,
                std::vector<std::vector<double>>& coefficients, Eigen::SparseMatrix<double>* gram = nullptr);
// The same with sharp edges: one unknown per wedge (wedges.h), coefficients
// [c][unknown]. A wedge whose triangles hold no pixel takes its vertex's
// primary value (a weak tie), so it costs nothing to code.
bool fit_spline(const TriMesh& mesh, const Wedges& wedges, int w, int h, const std::vector<const float*>& planes,
                std::vector<std::vector<double>>& coefficients, Eigen::SparseMatrix<double>* gram = nullptr);

// The pixel sums of the fit per triangle (Gram block and right-hand side in
// its barycentric coordinates): the rasterisation, which is most of a fit's
// cost. They do not depend on the wedges, so one rasterisation serves the
// fits of one mesh with and without sharp edges.
struct SplineSums {
    int channels = 0;
    std::vector<std::array<double, 6>> M;  // per triangle: M00 M01 M02 M11 M12 M22
    std::vector<double> L;                 // per triangle, corner, channel
    std::vector<double> F2;                // per triangle, channel: sum f^2 (spline_sums' `squares`)
};
// (threads > 1: runs of triangles on that many threads, the same sums.)
// squares: also the sums of f^2, for triangle_sse.
// (scale: the mesh's vertices in 1/scale pixel units, raster.h.)
SplineSums spline_sums(const TriMesh& mesh, const PlaneMoments& moments, int threads = 1, bool squares = false,
                       int scale = 1);
// The sums of mesh `from` for mesh `to` when both hold the same triangles
// (in any order, corners rotated): a flip planner's result, for instance.
// false if some triangle of `to` is not one of `from`'s.
bool carry_sums(const TriMesh& from, const SplineSums& sums, const TriMesh& to, SplineSums& out);
// Squared error, summed over channels, of the spline with `coefficients`
// ([c][unknown]; corner: triangle t's unknowns) on the pixels of triangle t,
// from sums made with squares: sum f^2 - 2 a.L + a^T M a, no pixel visited.
// (Rounding of the larger terms remains: ~1e-16 of sum f^2.)
double triangle_sse(const SplineSums& sums, size_t t, const std::array<int32_t, 3>& corner,
                    const std::vector<std::vector<double>>& coefficients);
// Pixels whose rendering is not the point sample (format version 9): the
// fit takes pixel `without.pixel[k]` as row k of `with` instead of row k of
// `without` (the same pixels, in the same order).
struct RowSwap {
    const PixelRows* without = nullptr;
    const PixelRows* with = nullptr;
};
// `sums` of the mesh at `scale` (its vertex pixels are those on pixel
// centres); `explained`, if given, receives sum over channels of a.F, the
// squared norm the fit removes (sum f^2 - explained is its squared error).
bool fit_spline(const TriMesh& mesh, const Wedges& wedges, const SplineSums& sums, int w, int h,
                const std::vector<const float*>& planes, std::vector<std::vector<double>>& coefficients,
                Eigen::SparseMatrix<double>* gram = nullptr, int scale = 1, const RowSwap* swap = nullptr,
                double* explained = nullptr);

}  // namespace gtri

namespace gtri {
// The fit (coefficients a*, Gram Phi) refitted with `swap`'s pixels taken
// as its rows: Phi' = Phi - sum b b^T + sum c c^T, F' = Phi a* - sum b f +
// sum c f (b the point rows, c the new ones), solved again. `gain`: how
// much more squared norm the refit explains (its error is that much lower
// than the fit's, before quantisation). False if the solve fails.
bool refit_with_swap(const Eigen::SparseMatrix<double>& gram, const std::vector<std::vector<double>>& coefficients,
                     const RowSwap& swap, const std::vector<const float*>& planes,
                     std::vector<std::vector<double>>& out, Eigen::SparseMatrix<double>& out_gram, double& gain);
}  // namespace gtri
