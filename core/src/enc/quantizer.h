// Rate-distortion quantisation of the spline coefficients (encoder only; the
// decoder just multiplies by the step).
//
// Rounding each L2 coefficient to the nearest multiple of the step is not the
// best lattice point: the hat functions overlap, so the pixels' squared error
// of coefficients a is the fit's own plus e^T Phi e, e = a - a* (Phi the Gram
// matrix, spline_fit.h), and neighbouring rounding errors add up. Starting
// from rounding, coordinate descent moves single values by one step when
// that lowers  e^T Phi e + lambda * bits,  the bits estimated from the
// residuals the coefficient coder will see (its own prediction).
#pragma once
#include <cstdint>
#include <vector>

#include <Eigen/SparseCore>

#include "format/coefficient_coder.h"
#include "format/value_snaps.h"

namespace gtri {

// `gram` is Phi (symmetric, unknowns x unknowns), `fit` the L2 coefficients
// of one channel, `graph` the coder's neighbour graph; lambda in squared
// error (coded units, summed over pixels) per bit, 0 for distortion only.
// `snaps` (value_snaps.h): the channel's snapped levels, nullptr or empty
// for the plain lattice q x step.
std::vector<int32_t> quantize_coefficients(const Eigen::SparseMatrix<double>& gram, const VertexGraph& graph,
                                           const std::vector<double>& fit, double step, double lambda,
                                           const Snaps* snaps = nullptr);

}  // namespace gtri
