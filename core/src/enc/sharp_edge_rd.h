// Rate-distortion choice of the sharp edges (encoder only).
//
// choose_sharp_edges (sharp_edges.h) proposes edges by the jump between
// per-triangle fits. Whether a proposed edge pays depends on the rate: it
// costs a flag and, where it splits a fan, one extra value per channel at
// each end; it saves the error a continuous spline makes across it. This
// stage unflags the edges whose saving is worth less than their bits:
//
//   dD(e) = the rise in squared error when the wedges e separates are
//           merged into one value each, the other values held (exact from
//           the Gram matrix Phi: the fit's residual is orthogonal to the
//           spline space, so any change d costs d^T Phi d);
//   dR(e) = the flag's bits plus the estimated bits of the merged-away
//           values (their residual against their neighbours' mean);
//
// and drops e when dD < lambda dR. Holding the other values makes dD an
// upper bound on the true rise, so the test keeps an edge when in doubt.
// Edges sharing a vertex change each other's wedges, so each round drops an
// independent set (smallest margin first) and refits the merged spline
// (Phi' = P^T Phi P, F' = P^T Phi a, no rasterisation).
#pragma once
#include <cstdint>
#include <vector>

#include <Eigen/SparseCore>

#include "format/coefficient_coder.h"
#include "common/mesh.h"

namespace gtri {

struct SharpEdgePrice {
    // Per coded channel: its quantiser step and the price of one of its
    // bits in that channel's squared error (coded units, summed over
    // pixels), and how much that error weighs in the image's.
    std::vector<double> step, lambda, weight;
    // The flag's price: bits saved when an edge stops being sharp, times
    // the price of a bit in weighted error.
    double flag_cost = 0;
};

// The spline on `mesh` with the sharp edges that pay.
struct SharpSpline {
    std::vector<uint8_t> sharp;                     // per interior edge; empty: none
    std::vector<std::vector<double>> coefficients;  // [channel][unknown]
    Eigen::SparseMatrix<double> gram;
    VertexGraph graph;
    // Format version 9: the sharp edges drawn anti-aliased (antialias.h),
    // coefficients and gram then those of that rendering's fit.
    bool antialias = false;
};

// `sharp`, `coefficients` and `gram` are a sharp-edge L2 fit on `mesh`
// (spline_fit.h). Returns false if a refit fails.
bool prune_sharp_edges(const TriMesh& mesh, const std::vector<uint8_t>& sharp,
                       const std::vector<std::vector<double>>& coefficients, const Eigen::SparseMatrix<double>& gram,
                       const SharpEdgePrice& price, SharpSpline& out);

}  // namespace gtri
