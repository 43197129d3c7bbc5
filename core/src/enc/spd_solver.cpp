#include "enc/spd_solver.h"

namespace gtri {

SpdSolver::SpdSolver(const Eigen::SparseMatrix<double>& G, double tolerance, int max_iterations, int right_hand_sides)
    : G_(G) {
    if (right_hand_sides > kDirectAbove) {
        direct_ = std::make_unique<Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>>(G_);
        if (direct_->info() == Eigen::Success) return;  // (cg_ok_ stays false: every solve is direct)
        direct_.reset();
    }
    cg_.setTolerance(tolerance);
    cg_.setMaxIterations(max_iterations);
    cg_.compute(G_);
    cg_ok_ = cg_.info() == Eigen::Success;
}

bool SpdSolver::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, const Eigen::VectorXd* guess) {
    if (cg_ok_) {
        x = guess ? Eigen::VectorXd(cg_.solveWithGuess(b, *guess)) : Eigen::VectorXd(cg_.solve(b));
        if (cg_.info() == Eigen::Success) return true;
    }
    if (!direct_) direct_ = std::make_unique<Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>>(G_);
    if (direct_->info() != Eigen::Success) return false;
    x = direct_->solve(b);
    return direct_->info() == Eigen::Success;
}

}  // namespace gtri
