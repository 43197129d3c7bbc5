// Selling's decomposition of a 2x2 symmetric positive definite matrix:
// D = sum_k rho_k v_k v_k^T with rho_k >= 0 and integer offsets v_k, found by
// Selling's algorithm on an obtuse superbase. It gives the causal adaptive
// stencil of Mirebeau's Riemannian fast marching (the 2D equivalent of FM-LBR).
#pragma once
#include <array>
#include <cstdint>

#include "geodesic/metric.h"

namespace gtri {

struct SellingStencil {
    std::array<std::array<int32_t, 2>, 3> offset;
    std::array<double, 3> weight;
};

// Fails (returns false) only if D is not positive definite or the reduction
// does not settle within its iteration bound.
bool selling_decompose(const Tensor2& D, SellingStencil& out);

}  // namespace gtri
