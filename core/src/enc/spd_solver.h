// Sparse symmetric positive definite solves for the L2 fits (spline_fit.cpp,
// sharp_edge_rd.cpp): Jacobi-preconditioned conjugate gradients, and a
// sparse LDLT factorisation, made on first need, for a right-hand side on
// which they stall. With more right-hand sides than kDirectAbove (one a
// channel: a render's passes) the factorisation is made up front and serves
// them all (a 36-channel render's encode spent 21 % of its time in CG
// solves, 7 % so).
#pragma once
#include <memory>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

namespace gtri {

class SpdSolver {
public:
    static constexpr int kDirectAbove = 4;
    // G must outlive the solver. tolerance: CG's relative residual.
    // right_hand_sides: how many solves will follow (above kDirectAbove:
    // the factorisation, and `guess` is not needed).
    SpdSolver(const Eigen::SparseMatrix<double>& G, double tolerance, int max_iterations, int right_hand_sides = 1);
    // x with G x = b, the iterations starting at `guess` (nullptr: zero).
    // false if the factorisation fails too.
    bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, const Eigen::VectorXd* guess = nullptr);

private:
    const Eigen::SparseMatrix<double>& G_;
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg_;
    bool cg_ok_ = false;
    std::unique_ptr<Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>> direct_;
};

}  // namespace gtri
