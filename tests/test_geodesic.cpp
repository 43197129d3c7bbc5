#include <gtest/gtest.h>

#include <cmath>

#include "geodesic/fast_marching.h"
#include "geodesic/fm_accuracy.h"
#include "geodesic/sampling.h"
#include "geodesic/selling.h"
#include "geodesic/metric.h"

using namespace gtri;

static Tensor2 rotated(double l1, double l2, double angle_deg) { return rotated_tensor(l1, l2, angle_deg); }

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


// Reference (issue 3): Mirebeau's HamiltonFastMarching, Riemann2, first order,
// 201x201: mean relative error 1.3% (ratio 1), 1.0-1.6% (10), 0.7-1.4% (100);
// max 7-16%; the mean falls by about 0.6x on 401x401. We must match or beat it.
TEST(FastMarching, ConstantMetricsMatchTheExactDistance) {
    for (double ratio : {1.0, 10.0, 100.0})
        for (double angle : {0.0, 22.5, 30.0, 45.0}) {
            Tensor2 H = rotated(1.0, ratio, angle);
            DistanceError coarse = constant_metric_error(201, H);
            const double mean_bound = ratio == 1.0 ? 0.013 : ratio == 10.0 ? 0.0125 : 0.011;
            EXPECT_LT(coarse.mean, mean_bound) << "ratio " << ratio << " angle " << angle;
            EXPECT_LT(coarse.max, 0.16) << "ratio " << ratio << " angle " << angle;
            DistanceError fine = constant_metric_error(401, H);
            EXPECT_LT(fine.mean, 0.75 * coarse.mean) << "refinement, ratio " << ratio << " angle " << angle;
        }
}

TEST(FastMarching, GeodesicBallsStretchAlongTheCheapDirection) {
    // H small along 30 degrees: distance grows slowly that way.
    Tensor2 H = rotated(1.0, 100.0, 30.0);
    const int n = 101, c = 50;
    GeodesicEngine e(constant_metric(n, n, H, 1.0));
    e.add_seed(c * n + c, 0);
    double along = e.distance()[size_t(c + 20) * n + c + 35];   // ~ (cos30, sin30) * 40
    double across = e.distance()[size_t(c + 35) * n + c - 20];  // ~ perpendicular * 40
    EXPECT_LT(along * 5, across);
}



TEST(FastMarching, IncrementalInsertionEqualsAMultiSourceRun) {
    const int w = 90, h = 70;
    std::vector<float> img(size_t(w * h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img[size_t(y * w + x)] = float((x + 2 * y > 110 ? 0.8 : 0.1) + 0.002 * x);
    MetricField m = make_metric({img.data()}, w, h, MetricParams());
    GeodesicEngine inc(m);
    std::vector<int32_t> seeds = farthest_point_sampling(inc, {0, w - 1, (h - 1) * w, h * w - 1}, 60);
    ASSERT_EQ(seeds.size(), 60u);
    GeodesicEngine scratch(m);
    std::vector<int32_t> labels(seeds.size());
    for (size_t i = 0; i < labels.size(); ++i) labels[i] = int32_t(i);
    scratch.add_seeds(seeds, labels);
    size_t label_diff = 0;
    for (size_t i = 0; i < size_t(w * h); ++i) {
        ASSERT_NEAR(inc.distance()[i], scratch.distance()[i], 1e-12 + 1e-9 * scratch.distance()[i]) << "pixel " << i;
        label_diff += inc.labels()[i] != scratch.labels()[i];
    }
    EXPECT_EQ(label_diff, 0u);
    // Incremental work: far below 60 full propagations.
    EXPECT_LT(double(inc.solves()), 60.0 * 0.25 * double(scratch.solves()));
}

// An engine that takes its metric (and frees it early) is the same engine:
// the same distances and labels, to the bit, as one built from a copy.
TEST(FastMarching, AnEngineBuiltFromAMovedMetricIsTheSame) {
    const int w = 77, h = 61;
    std::vector<float> img(size_t(w * h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img[size_t(y * w + x)] = float((x * x + y * y < 1600 ? 0.9 : 0.2) + 0.003 * y);
    MetricField m = make_metric({img.data()}, w, h, MetricParams());
    GeodesicEngine kept(m);
    MetricField moved = m;
    GeodesicEngine taken(std::move(moved));
    EXPECT_TRUE(moved.H.empty());
    const std::vector<int32_t> seeds = {0, w - 1, (h - 1) * w, h * w - 1, 30 * w + 40, 10 * w + 5};
    std::vector<int32_t> labels(seeds.size());
    for (size_t i = 0; i < labels.size(); ++i) labels[i] = int32_t(i);
    kept.add_seeds(seeds, labels);
    taken.add_seeds(seeds, labels);
    EXPECT_EQ(kept.max_offset(), taken.max_offset());
    for (size_t i = 0; i < size_t(w * h); ++i) {
        ASSERT_EQ(kept.distance()[i], taken.distance()[i]) << "pixel " << i;
        ASSERT_EQ(kept.labels()[i], taken.labels()[i]) << "pixel " << i;
    }
    EXPECT_EQ(kept.solves(), taken.solves());
}

TEST(FastMarching, LabelsPartitionTheGridAndCellsAreConnected) {
    const int n = 80;
    GeodesicEngine e(constant_metric(n, n, rotated(1.0, 10.0, 22.5), 1.0));
    std::vector<int32_t> seeds = farthest_point_sampling(e, {0, n - 1, (n - 1) * n, n * n - 1}, 40);
    const auto& L = e.labels();
    for (int32_t l : L) ASSERT_TRUE(l >= 0 && l < int32_t(seeds.size()));
    for (size_t s = 0; s < seeds.size(); ++s) EXPECT_EQ(L[size_t(seeds[s])], int32_t(s));
    // Flood fill each cell from its seed (8-connectivity): reaches the whole cell.
    std::vector<int> cell_size(seeds.size(), 0), reached(seeds.size(), 0);
    for (int32_t l : L) ++cell_size[size_t(l)];
    std::vector<char> seen(size_t(n * n), 0);
    for (size_t s = 0; s < seeds.size(); ++s) {
        std::vector<int32_t> stack = {seeds[s]};
        seen[size_t(seeds[s])] = 1;
        while (!stack.empty()) {
            int32_t p = stack.back();
            stack.pop_back();
            ++reached[s];
            int x = p % n, y = p / n;
            const int nx[8] = {x - 1, x + 1, x, x, x - 1, x + 1, x - 1, x + 1};
            const int ny[8] = {y, y, y - 1, y + 1, y - 1, y - 1, y + 1, y + 1};
            for (int k = 0; k < 8; ++k) {
                if (nx[k] < 0 || ny[k] < 0 || nx[k] >= n || ny[k] >= n) continue;
                int32_t q = ny[k] * n + nx[k];
                if (!seen[size_t(q)] && L[size_t(q)] == int32_t(s)) {
                    seen[size_t(q)] = 1;
                    stack.push_back(q);
                }
            }
        }
        EXPECT_EQ(reached[s], cell_size[s]) << "cell " << s << " is not connected";
    }
}

TEST(FarthestPointSampling, SamplesCrowdNearAnObliqueEdgeAndCellsStretchAlongIt) {
    const int n = 128;
    const double angle = 30.0 * M_PI / 180.0;
    const double ex = std::cos(angle), ey = std::sin(angle);  // edge direction
    std::vector<float> img(size_t(n * n));
    auto signed_dist = [&](double x, double y) { return (x - n / 2.0) * -ey + (y - n / 2.0) * ex; };
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) img[size_t(y * n + x)] = signed_dist(x, y) > 0 ? 0.8f : 0.2f;
    MetricField m = make_metric({img.data()}, n, n, MetricParams());
    GeodesicEngine e(m);
    std::vector<int32_t> seeds = farthest_point_sampling(e, {0, n - 1, (n - 1) * n, n * n - 1}, 80);
    // Crowding: the band within 8 px of the edge is ~13% of the area.
    int near = 0;
    for (int32_t s : seeds)
        if (std::abs(signed_dist(s % n, s / n)) < 8) ++near;
    EXPECT_GT(near, int(seeds.size()) / 2);
    // Elongation: cells touching the edge have their principal axis along it.
    const auto& L = e.labels();
    std::vector<double> sx(seeds.size()), sy(seeds.size()), sxx(seeds.size()), sxy(seeds.size()),
        syy(seeds.size()), cnt(seeds.size());
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            size_t l = size_t(L[size_t(y * n + x)]);
            sx[l] += x; sy[l] += y; sxx[l] += double(x) * x; sxy[l] += double(x) * y; syy[l] += double(y) * y; cnt[l] += 1;
        }
    int checked = 0, elongated = 0;
    double ratio_sum = 0;
    for (size_t l = 0; l < seeds.size(); ++l) {
        int s = seeds[l];
        if (std::abs(signed_dist(s % n, s / n)) > 3 || cnt[l] < 20) continue;
        // Keep cells away from the image border.
        int x = s % n, y = s / n;
        if (x < 12 || y < 12 || x > n - 13 || y > n - 13) continue;
        double mx = sx[l] / cnt[l], my = sy[l] / cnt[l];
        Tensor2 C{sxx[l] / cnt[l] - mx * mx, sxy[l] / cnt[l] - mx * my, syy[l] / cnt[l] - my * my};
        double mu1, mu2, e1x, e1y;
        eigen_split(C, mu1, mu2, e1x, e1y);
        // Major axis = eigenvector of mu2, perpendicular to e1.
        double ax = -e1y, ay = e1x;
        double cosang = std::abs(ax * ex + ay * ey);
        ++checked;
        ratio_sum += mu2 / std::max(mu1, 1e-9);
        if (cosang > std::cos(25.0 * M_PI / 180.0)) ++elongated;
    }
    ASSERT_GE(checked, 5);
    // Principal axes along the edge, and second moments at least 3:1 on
    // average (an isotropic cell would be 1:1 with a random axis).
    EXPECT_GE(elongated, checked * 9 / 10) << elongated << " of " << checked;
    EXPECT_GE(ratio_sum / checked, 3.0);
}
