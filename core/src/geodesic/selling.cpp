#include "geodesic/selling.h"

namespace gtri {

static inline double dot_D(const Tensor2& D, const std::array<int32_t, 2>& a, const std::array<int32_t, 2>& b) {
    return D.xx * a[0] * b[0] + D.xy * (a[0] * b[1] + a[1] * b[0]) + D.yy * a[1] * b[1];
}

bool selling_decompose(const Tensor2& D, SellingStencil& out) {
    if (!(D.xx > 0 && D.yy > 0 && D.xx * D.yy - D.xy * D.xy > 0)) return false;
    std::array<std::array<int32_t, 2>, 3> b = {{{1, 0}, {0, 1}, {-1, -1}}};
    // Selling step: while some pair is not obtuse (<b_i, D b_j> > 0), replace
    // (b_i, b_j, b_k) by (-b_i, b_j, b_i - b_j). Each step lowers the sum of
    // the D-norms, so it ends; 200 steps cover condition numbers far beyond
    // what the metric's clamp allows.
    for (int iter = 0; iter < 200; ++iter) {
        bool changed = false;
        for (int i = 0; i < 3 && !changed; ++i) {
            int j = (i + 1) % 3, k = (i + 2) % 3;
            if (dot_D(D, b[i], b[j]) > 0) {
                std::array<int32_t, 2> bi = b[i], bj = b[j];
                b[i] = {-bi[0], -bi[1]};
                b[j] = bj;
                b[k] = {bi[0] - bj[0], bi[1] - bj[1]};
                changed = true;
            }
        }
        if (!changed) {
            // D = sum_k -<b_i, D b_j> b_k^perp (b_k^perp)^T, {i, j, k} = {0, 1, 2}.
            for (int k = 0; k < 3; ++k) {
                int i = (k + 1) % 3, j = (k + 2) % 3;
                out.weight[size_t(k)] = -dot_D(D, b[i], b[j]);
                out.offset[size_t(k)] = {-b[k][1], b[k][0]};
            }
            return true;
        }
    }
    return false;
}

}  // namespace gtri
