#include "enc/quantizer.h"

#include <algorithm>
#include <cmath>

namespace gtri {

namespace {

// Values are kept within +-2^29, well inside the +-2^30 the decoder
// accepts (coefficient_coder.cpp).
constexpr double kMaxValue = 536870912.0;

// Bits of a residual under the coder's binarisation (range_coder.h): a zero
// flag, then a sign and the Exp-Golomb magnitude. The zero flag's cost comes
// from how many residuals rounding leaves at zero; the rest is the static
// code length, which the adaptive models only undercut a little.
struct ResidualBits {
    double zero = 1.0, nonzero = 1.0;
    double operator()(int64_t r) const {
        if (r == 0) return zero;
        const uint64_t m = uint64_t(r < 0 ? -r : r) - 1;
        int e = 0;
        while ((m + 1) >> (e + 1)) ++e;
        return nonzero + 1.0 + double(2 * e + 1);
    }
};

class Descent {
public:
    Descent(const VertexGraph& g, const std::vector<int32_t>& q, const ResidualBits& bits) : g_(g), q_(q), bits_(bits) {}

    // Bits of every residual that depends on q[i]: its own, those of its
    // later neighbours (they predict from it) and the next unknown's (it
    // predicts from the previous value when it has no coded neighbour).
    double local_bits(size_t i) const {
        double b = residual_bits(i);
        for (int32_t e = g_.start[i]; e < g_.start[i + 1]; ++e) {
            const size_t j = size_t(g_.list[size_t(e)]);
            if (j > i && j != i + 1) b += residual_bits(j);
        }
        if (i + 1 < q_.size()) b += residual_bits(i + 1);
        return b;
    }

private:
    double residual_bits(size_t j) const {
        int ctx;
        const int32_t last = j > 0 ? q_[j - 1] : 0;
        return bits_(int64_t(q_[j]) - predict_coefficient(g_, q_, j, last, ctx));
    }
    const VertexGraph& g_;
    const std::vector<int32_t>& q_;
    const ResidualBits& bits_;
};

}  // namespace

std::vector<int32_t> quantize_coefficients(const Eigen::SparseMatrix<double>& gram, const VertexGraph& graph,
                                           const std::vector<double>& fit, double step, double lambda,
                                           const Snaps* snaps) {
    const size_t n = fit.size();
    std::vector<int32_t> q(n);
    const bool snapped = snaps && !snaps->empty();
    // The decoded value of level v (q * step off the snapped levels).
    auto value = [&](double v) { return snapped ? snapped_value(*snaps, step, int32_t(v)) : v * step; };
    Eigen::VectorXd err(static_cast<Eigen::Index>(n));  // value(q) - fit
    for (size_t i = 0; i < n; ++i) {
        const double nearest = snapped ? double(nearest_level(*snaps, step, fit[i])) : std::round(fit[i] / step);
        q[i] = int32_t(std::clamp(nearest, -kMaxValue, kMaxValue));
        err[Eigen::Index(i)] = value(double(q[i])) - fit[i];
    }
    if (n == 0 || size_t(gram.rows()) != n || size_t(gram.cols()) != n || graph.start.size() != n + 1) return q;

    ResidualBits bits;
    if (lambda > 0) {
        size_t zeros = 0;
        for (size_t i = 0; i < n; ++i) {
            int ctx;
            zeros += q[i] == predict_coefficient(graph, q, i, i > 0 ? q[i - 1] : 0, ctx);
        }
        const double p0 = std::clamp(double(zeros) / double(n), 0.02, 0.98);
        bits.zero = -std::log2(p0);
        bits.nonzero = -std::log2(1.0 - p0);
    }
    Descent descent(graph, q, bits);

    // Phi err: the gradient of the squared error, kept up to date as values move.
    Eigen::VectorXd grad = gram * err;
    const Eigen::VectorXd diag = gram.diagonal();
    for (int pass = 0; pass < 3; ++pass) {
        size_t moved = 0;
        for (size_t i = 0; i < n; ++i) {
            const Eigen::Index k = Eigen::Index(i);
            const double base = lambda > 0 ? descent.local_bits(i) : 0.0;
            double best = 0.0;
            int best_d = 0;
            for (int d : {-1, 1}) {
                // Each value stays next to its fit: rounded down or up (the
                // level on the fit's other side).
                const double next = double(q[i]) + d;
                if (std::fabs(next) > kMaxValue) continue;
                const double here = value(double(q[i])), there = value(next);
                if (std::fabs(there - fit[i]) >= (snapped ? std::fabs(there - here) : step)) continue;
                // Change of e^T Phi e when e_i moves by delta = there - here.
                const double delta = snapped ? there - here : step * d;
                double cost = delta * delta * diag[k] + 2.0 * delta * grad[k];
                if (lambda > 0) {
                    q[i] += d;
                    cost += lambda * (descent.local_bits(i) - base);
                    q[i] -= d;
                }
                if (cost < best - 1e-15) {
                    best = cost;
                    best_d = d;
                }
            }
            if (best_d == 0) continue;
            const double delta = snapped ? value(double(q[i]) + best_d) - value(double(q[i])) : step * best_d;
            q[i] += best_d;
            for (Eigen::SparseMatrix<double>::InnerIterator it(gram, k); it; ++it)
                grad[it.row()] += delta * it.value();
            ++moved;
        }
        if (moved == 0) break;
    }
    return q;
}

}  // namespace gtri
