// The rate-distortion quantiser: its distortion model (the Gram matrix) must
// agree with the pixels, and its choices must never be worse than rounding.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/delaunay.h"
#include "enc/quantizer.h"
#include "common/raster.h"
#include "enc/spline_fit.h"
#include "test_util.h"
#include "format/wedges.h"

using namespace gtri;

namespace {

struct Case {
    int w = 72, h = 54;
    gtri::Image img;
    TriMesh mesh;
    std::vector<std::vector<double>> fit;
    Eigen::SparseMatrix<double> gram;
    VertexGraph graph;
};

Case make_case(unsigned seed) {
    Case c;
    std::mt19937 rng(seed);
    c.img = gtri_test::make_image(c.w, c.h, 1, [](int x, int y, int) {
        return float(0.5 + 0.3 * std::sin(0.21 * x) * std::cos(0.17 * y) + (x + 2 * y > 90 ? 0.2 : 0.0));
    });
    std::vector<Point> pts = {{0, 0}, {c.w - 1, 0}, {0, c.h - 1}, {c.w - 1, c.h - 1}};
    for (int i = 0; i < 120; ++i) pts.push_back({int(rng() % unsigned(c.w)), int(rng() % unsigned(c.h))});
    std::sort(pts.begin(), pts.end());
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
    EXPECT_TRUE(delaunay_triangulate(pts, c.mesh));
    EXPECT_TRUE(fit_spline(c.mesh, c.w, c.h, {c.img.plane(0)}, c.fit, &c.gram));
    c.graph = unknown_graph(build_wedges(c.mesh, {}));
    return c;
}

double pixel_sse(const Case& c, const std::vector<int32_t>& q, double step) {
    std::vector<float> vals(q.size()), out(size_t(c.w) * c.h);
    for (size_t i = 0; i < q.size(); ++i) vals[i] = float(q[i] * step);
    render_plane(c.mesh, vals.data(), c.w, c.h, out.data());
    double s = 0;
    for (size_t i = 0; i < out.size(); ++i) s += std::pow(double(out[i]) - c.img.plane(0)[i], 2);
    return s;
}

std::vector<int32_t> rounded(const std::vector<double>& fit, double step) {
    std::vector<int32_t> q(fit.size());
    for (size_t i = 0; i < q.size(); ++i) q[i] = int32_t(std::lround(fit[i] / step));
    return q;
}

}  // namespace

TEST(Quantizer, DistortionOnlyBeatsRoundingOnThePixels) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
        Case c = make_case(seed);
        for (double step : {1.0 / 16, 1.0 / 64}) {
            const std::vector<int32_t> r = rounded(c.fit[0], step);
            const std::vector<int32_t> q = quantize_coefficients(c.gram, c.graph, c.fit[0], step, 0.0);
            ASSERT_EQ(q.size(), r.size());
            size_t moved = 0;
            for (size_t i = 0; i < q.size(); ++i) {
                // Rounded down or up, never further.
                EXPECT_LT(std::fabs(q[i] * step - c.fit[0][i]), step) << i;
                moved += q[i] != r[i];
            }
            EXPECT_GT(moved, 0u) << "rounding is not the best lattice point on overlapping hats";
            // The Gram model's prediction, checked on the rendered pixels.
            EXPECT_LT(pixel_sse(c, q, step), pixel_sse(c, r, step)) << "seed " << seed << " step " << step;
        }
    }
}

TEST(Quantizer, RateTermTradesErrorForSmallerResiduals) {
    Case c = make_case(7);
    const double step = 1.0 / 32;
    const std::vector<int32_t> q0 = quantize_coefficients(c.gram, c.graph, c.fit[0], step, 0.0);
    const double lambda = 0.5 * step * step * c.gram.diagonal().mean();
    const std::vector<int32_t> q1 = quantize_coefficients(c.gram, c.graph, c.fit[0], step, lambda);
    // Sum of |residual| under the coder's own prediction.
    auto residuals = [&](const std::vector<int32_t>& q) {
        int64_t s = 0;
        for (size_t i = 0; i < q.size(); ++i) {
            int ctx;
            s += std::llabs(int64_t(q[i]) - predict_coefficient(c.graph, q, i, i ? q[i - 1] : 0, ctx));
        }
        return s;
    };
    EXPECT_LT(residuals(q1), residuals(q0));
    EXPECT_GT(pixel_sse(c, q1, step), pixel_sse(c, q0, step));
    // Still a neighbour of the fit.
    for (size_t i = 0; i < q1.size(); ++i) EXPECT_LT(std::fabs(q1[i] * step - c.fit[0][i]), step);
}
