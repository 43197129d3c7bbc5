// Sparse symmetric positive definite solves for the L2 fits (spline_fit.cpp,
// sharp_edge_rd.cpp): Jacobi-preconditioned conjugate gradients, and a
// sparse LDLT factorisation, made on first need, for a right-hand side on
// which they stall.
#pragma once
#include <memory>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

namespace gtri {

class SpdSolver {
public:
    // G must outlive the solver. tolerance: CG's relative residual.
    SpdSolver(const Eigen::SparseMatrix<double>& G, double tolerance, int max_iterations);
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
