// The rate-distortion choice of sharp edges: its refit must be the L2 fit of
// the wedges it keeps, it must drop edges that buy nothing and keep the ones
// a step needs.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/delaunay.h"
#include "common/raster.h"
#include "enc/sharp_edge_rd.h"
#include "enc/sharp_edges.h"
#include "enc/spline_fit.h"
#include "test_util.h"
#include "format/wedges.h"

using namespace gtri;

namespace {

constexpr int kW = 96, kH = 72;

struct Case {
    gtri::Image img;
    TriMesh mesh;
    std::vector<uint8_t> sharp;
    std::vector<std::vector<double>> fit;
    Eigen::SparseMatrix<double> gram;
};

// A random Delaunay mesh of `img`, sharp edges proposed at `threshold`.
Case make_case(gtri::Image img, double threshold, unsigned seed) {
    Case c;
    c.img = std::move(img);
    std::mt19937 rng(seed);
    std::vector<Point> pts = {{0, 0}, {kW - 1, 0}, {0, kH - 1}, {kW - 1, kH - 1}};
    for (int i = 0; i < 260; ++i) pts.push_back({int(rng() % unsigned(kW)), int(rng() % unsigned(kH))});
    std::sort(pts.begin(), pts.end());
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
    EXPECT_TRUE(delaunay_triangulate(pts, c.mesh));
    const std::vector<const float*> planes = {c.img.plane(0)};
    c.sharp = choose_sharp_edges(c.mesh, PlaneMoments(planes, kW, kH), threshold);
    EXPECT_TRUE(fit_spline(c.mesh, build_wedges(c.mesh, c.sharp), kW, kH, planes, c.fit, &c.gram));
    return c;
}

SharpEdgePrice price_at(double step, double per_bit) {
    SharpEdgePrice p;
    p.step = {step};
    p.lambda = {per_bit};
    p.weight = {1.0};
    p.flag_cost = 2.0 * per_bit;
    return p;
}

double pixel_sse(const Case& c, const std::vector<uint8_t>& sharp, const std::vector<double>& values) {
    const Wedges w = build_wedges(c.mesh, sharp);
    std::vector<float> vals(values.begin(), values.end()), out(size_t(kW) * kH);
    render_plane(c.mesh, w.corner, vals.data(), kW, kH, out.data());
    double s = 0;
    for (size_t i = 0; i < out.size(); ++i) s += std::pow(double(out[i]) - c.img.plane(0)[i], 2);
    return s;
}

size_t count(const std::vector<uint8_t>& s) { return size_t(std::count(s.begin(), s.end(), uint8_t(1))); }

gtri::Image smooth_image() {
    return gtri_test::make_image(kW, kH, 1, [](int x, int y, int) {
        return float(0.5 + 0.25 * std::sin(0.11 * x + 0.07 * y) + 0.002 * ((x * 7 + y * 13) % 5));
    });
}

gtri::Image step_image() {
    return gtri_test::make_image(kW, kH, 1, [](int x, int y, int) {
        return float((y < 0.5 * x + 10 ? 0.2 : 0.8) + 0.05 * std::sin(0.1 * x));
    });
}

}  // namespace

TEST(SharpEdgeRd, RefitIsTheL2FitOfTheKeptWedges) {
    Case c = make_case(smooth_image(), 0.002, 3);
    ASSERT_GT(count(c.sharp), 20u);
    SharpSpline s;
    ASSERT_TRUE(prune_sharp_edges(c.mesh, c.sharp, c.fit, c.gram, price_at(1.0 / 64, 1e-3), s));
    ASSERT_LT(count(s.sharp), count(c.sharp));
    std::vector<std::vector<double>> fresh;
    ASSERT_TRUE(fit_spline(c.mesh, build_wedges(c.mesh, s.sharp), kW, kH, {c.img.plane(0)}, fresh));
    ASSERT_EQ(fresh[0].size(), s.coefficients[0].size());
    // Equal up to the weak ties that pin pixel-less wedges (1e-6).
    for (size_t i = 0; i < fresh[0].size(); ++i) EXPECT_NEAR(fresh[0][i], s.coefficients[0][i], 1e-4) << i;
    EXPECT_EQ(s.gram.rows(), Eigen::Index(fresh[0].size()));
    EXPECT_EQ(s.graph.start.size(), fresh[0].size() + 1);
}

TEST(SharpEdgeRd, DropsWhatDoesNotPayAndOnlyThat) {
    Case c = make_case(smooth_image(), 0.002, 5);
    const size_t proposed = count(c.sharp);
    ASSERT_GT(proposed, 20u);
    // Free bits: nothing goes, not even the edges that split no fan.
    SharpSpline keep;
    ASSERT_TRUE(prune_sharp_edges(c.mesh, c.sharp, c.fit, c.gram, price_at(1.0 / 64, 0.0), keep));
    EXPECT_EQ(keep.sharp, c.sharp);
    // At a real price almost every proposal on a smooth image goes, and
    // the error rises by less than the bits saved are worth.
    const double per_bit = 1e-3;
    SharpSpline s;
    ASSERT_TRUE(prune_sharp_edges(c.mesh, c.sharp, c.fit, c.gram, price_at(1.0 / 64, per_bit), s));
    EXPECT_LT(count(s.sharp) * 5, proposed) << count(s.sharp) << " of " << proposed;
    const double before = pixel_sse(c, c.sharp, c.fit[0]), after = pixel_sse(c, s.sharp, s.coefficients[0]);
    const double values_saved = double(c.fit[0].size() - s.coefficients[0].size());
    EXPECT_GE(after, before - 1e-9);
    EXPECT_LT(after - before, per_bit * (values_saved + 2.0 * double(proposed - count(s.sharp))));
}

TEST(SharpEdgeRd, KeepsTheEdgesAStepNeeds) {
    Case c = make_case(step_image(), 0.05, 7);
    ASSERT_GT(count(c.sharp), 10u);
    SharpSpline s;
    ASSERT_TRUE(prune_sharp_edges(c.mesh, c.sharp, c.fit, c.gram, price_at(1.0 / 64, 1e-3), s));
    std::vector<std::vector<double>> continuous;
    ASSERT_TRUE(fit_spline(c.mesh, kW, kH, {c.img.plane(0)}, continuous));
    const double sharp_sse = pixel_sse(c, c.sharp, c.fit[0]);
    const double kept_sse = pixel_sse(c, s.sharp, s.coefficients[0]);
    const double smooth_sse = pixel_sse(c, {}, continuous[0]);
    EXPECT_GT(count(s.sharp) * 2, count(c.sharp));
    // Nearly all of what the proposed edges bought is kept.
    EXPECT_LT(kept_sse - sharp_sse, 0.1 * (smooth_sse - sharp_sse));
}
