// Accuracy of the fast marching against the exact distance of a constant
// metric: one seed at the centre of an n x n grid, relative error of U
// against sqrt(x^T H x) over the pixels at least 10 px (scaled with n, as on
// a 201 x 201 grid) from the seed. Shared by the unit test and the benchmark.
#pragma once
#include "geodesic/metric.h"

namespace gtri {

struct DistanceError {
    double mean = 0, max = 0;
};

// H = l1 u u^T + l2 u_perp u_perp^T with u at angle_deg from the x axis.
Tensor2 rotated_tensor(double l1, double l2, double angle_deg);

DistanceError constant_metric_error(int n, const Tensor2& H);

}  // namespace gtri
