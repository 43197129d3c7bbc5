#include <gtest/gtest.h>

#include <cmath>

#include "fast_marching.h"
#include "sampling.h"
#include "selling.h"

using namespace gtri;

static Tensor2 rotated(double l1, double l2, double angle_deg) {
    double a = angle_deg * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
    // l1 along (c, s), l2 across.
    return {l1 * c * c + l2 * s * s, (l1 - l2) * c * s, l1 * s * s + l2 * c * c};
}

TEST(Selling, DecompositionReconstructsTheTensor) {
    for (double ratio : {1.0, 10.0, 100.0, 1000.0})
        for (double ang : {0.0, 13.0, 22.5, 30.0, 45.0, 71.0, 120.0}) {
            Tensor2 D = rotated(1.0, ratio, ang);
            SellingStencil s;
            ASSERT_TRUE(selling_decompose(D, s));
            Tensor2 R;
            for (int k = 0; k < 3; ++k) {
                EXPECT_GE(s.weight[size_t(k)], -1e-12);
                double x = s.offset[size_t(k)][0], y = s.offset[size_t(k)][1];
                R.xx += s.weight[size_t(k)] * x * x;
                R.xy += s.weight[size_t(k)] * x * y;
                R.yy += s.weight[size_t(k)] * y * y;
            }
            EXPECT_NEAR(R.xx, D.xx, 1e-9 * ratio);
            EXPECT_NEAR(R.xy, D.xy, 1e-9 * ratio);
            EXPECT_NEAR(R.yy, D.yy, 1e-9 * ratio);
        }
}
