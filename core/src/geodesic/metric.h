// The Riemannian metric of the paper (eq. 4-5), from the structure tensor.
//
// Assumed scaling (the defaults alpha = 0.75 and epsilon = 1e-5 come from the
// paper with these conventions): sample values in [0, 1]; positions in
// unit-square coordinates, i.e. one pixel = 1/n with n = max(width, height);
// gradients in those units (a full-contrast one-pixel step is about n/2).
#pragma once
#include <array>
#include <cstddef>
#include <vector>

namespace gtri {

struct MetricParams {
    double alpha = 0.75;        // anisotropic adaptivity; 0 = isotropic, uniform
    double epsilon = 1e-5;      // isotropic adaptivity floor (eq. 5)
    // Gaussian width of the tensor smoothing, in pixels: the paper's 5/n.
    double sigma_pixels = 5.0;
    // Clamp on lambda2/lambda1 of H: geodesic balls at most sqrt(100) = 10
    // times longer than wide. It bounds the stencil size of the fast marching
    // (offset norms grow like the square root of this ratio) and keeps the
    // meshing robust on noise-free step edges where mu1 is ~0.
    double max_anisotropy = 100.0;
    // Clamp on the density range: no eigenvalue below (the 99th percentile
    // of lambda2) / max_density_ratio. With the paper's epsilon alone, flat
    // areas cost ~10^-7 of an edge's crossing, their Voronoi cells become huge
    // rings around the edge cells and the dual is no triangulation at all.
    double max_density_ratio = 300.0;
};

// Symmetric 2x2 tensor [xx xy; xy yy].
struct Tensor2 {
    double xx = 0, xy = 0, yy = 0;
};

struct MetricField {
    int width = 0, height = 0;
    double pixel = 1.0;            // grid spacing in unit-square coordinates (1/n)
    std::vector<Tensor2> H;        // per pixel
    const Tensor2& at(int x, int y) const { return H[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
};

// The settings the encoder uses. They differ from the paper's in sigma: 2.5
// pixels gives both more elongated triangles along step edges (mean
// length/width 3.9 against 2.7 at 40 vertices on an oblique edge) and the
// better PSNR at 1000-2000 vertices on camera and phantom.
inline MetricParams codec_metric_params(double alpha) {
    MetricParams p;
    p.alpha = alpha;
    p.sigma_pixels = 2.5;
    return p;
}

// Structure tensor of the channels (summed), smoothed by G_sigma.
std::vector<Tensor2> structure_tensor(const std::vector<const float*>& planes, int w, int h,
                                      double sigma_pixels);

// H from the structure tensor (eq. 5), with the anisotropy clamp.
MetricField make_metric(const std::vector<const float*>& planes, int w, int h, const MetricParams& p);

// A constant metric (tests, and the isotropic baseline).
MetricField constant_metric(int w, int h, const Tensor2& H, double pixel);

// Eigen-decomposition of a symmetric 2x2 tensor: mu1 <= mu2, e1 unit vector of mu1.
void eigen_split(const Tensor2& T, double& mu1, double& mu2, double& e1x, double& e1y);

}  // namespace gtri
