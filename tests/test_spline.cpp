#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <new>
#include <limits>

#include "common/delaunay.h"
#include "format/flip_coder.h"
#include "enc/plane_moments.h"
#include "common/raster.h"
#include "enc/sharp_edges.h"
#include "enc/spline_fit.h"
#include "test_util.h"

using namespace gtri;

static TriMesh some_mesh(int w, int h, int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<Point> pts = {{0, 0}, {w - 1, 0}, {0, h - 1}, {w - 1, h - 1}};
    for (int i = 0; i < n; ++i) pts.push_back({int(rng() % unsigned(w)), int(rng() % unsigned(h))});
    std::sort(pts.begin(), pts.end());
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
    TriMesh m;
    EXPECT_TRUE(delaunay_triangulate(pts, m));
    return m;
}

TEST(Raster, EveryPixelCentreInExactlyOneTriangle) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
        const int w = 37 + int(seed) * 11, h = 23 + int(seed) * 7;
        TriMesh m = some_mesh(w, h, 40 * int(seed), seed);
        ASSERT_TRUE(m.is_valid_rectangle_triangulation(w, h));
        std::vector<uint8_t> hits;
        pixel_owners(m, w, h, &hits);
        for (size_t i = 0; i < hits.size(); ++i) ASSERT_EQ(hits[i], 1) << "pixel " << i % w << "," << i / w;
    }
}

TEST(Raster, GridMeshWithManyCollinearEdgesIsWatertight) {
    // Points on a regular lattice: every pixel on some edge or vertex.
    std::vector<Point> pts;
    for (int y = 0; y <= 40; y += 8)
        for (int x = 0; x <= 48; x += 6) pts.push_back({x, y});
    TriMesh m;
    ASSERT_TRUE(delaunay_triangulate(pts, m));
    std::vector<uint8_t> hits;
    pixel_owners(m, 49, 41, &hits);
    for (uint8_t c : hits) ASSERT_EQ(c, 1);
}

// The decoder renders large images on several threads: the pixels must be
// those of one thread, every one painted (NaN marks the unpainted).
TEST(Raster, RenderingOnThreadsPaintsTheSamePixels) {
    const int w = 640, h = 480;  // above the size where rendering splits
    TriMesh m = some_mesh(w, h, 3000, 11);
    std::mt19937 rng(4);
    std::vector<float> vals(m.vertices.size());
    for (float& v : vals) v = float(rng() % 1000) / 999.0f;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::vector<float> one(size_t(w) * h, nan);
    render_plane(m, m.tris, vals.data(), w, h, one.data(), 1);
    for (int threads : {2, 3, 4}) {
        std::vector<float> many(size_t(w) * h, nan);
        render_plane(m, m.tris, vals.data(), w, h, many.data(), threads);
        for (size_t i = 0; i < many.size(); ++i) {
            ASSERT_FALSE(std::isnan(many[i])) << "pixel " << i << ", " << threads << " threads";
            ASSERT_EQ(many[i], one[i]) << "pixel " << i << ", " << threads << " threads";
        }
    }
}

// The renderer has its own pixel loop (weights from w + k a, not stepped):
// it must give bit for bit the spline raster_triangle's weights give, and a
// vertex's pixel its own value. Thin triangles (long rows through vertices)
// and a lattice (rows along edges) both.
TEST(Raster, RenderingEqualsTheBarycentricSplineExactly) {
    std::vector<TriMesh> meshes = {some_mesh(301, 67, 400, 21)};
    {
        std::vector<Point> pts;
        for (int y = 0; y <= 40; y += 8)
            for (int x = 0; x <= 48; x += 6) pts.push_back({x, y});
        meshes.emplace_back();
        ASSERT_TRUE(delaunay_triangulate(pts, meshes.back()));
    }
    for (const TriMesh& m : meshes) {
        int w = 0, h = 0;
        for (const Point& p : m.vertices) w = std::max(w, p[0] + 1), h = std::max(h, p[1] + 1);
        std::mt19937 rng(9);
        std::vector<float> vals(m.vertices.size());
        for (float& v : vals) v = float(rng() % 100000) / 99999.0f;
        std::vector<float> want(size_t(w) * h, std::numeric_limits<float>::quiet_NaN());
        for (size_t t = 0; t < m.tris.size(); ++t) {
            const auto& T = m.tris[t];
            raster_triangle(m, int(t), w, [&](size_t p, double b0, double b1, double b2) {
                want[p] = float(b0 * vals[size_t(T[0])] + b1 * vals[size_t(T[1])] + b2 * vals[size_t(T[2])]);
            });
        }
        for (size_t v = 0; v < m.vertices.size(); ++v)
            want[size_t(m.vertices[v][1]) * w + size_t(m.vertices[v][0])] = vals[v];
        std::vector<float> got(want.size(), -1.0f);
        render_plane(m, m.tris, vals.data(), w, h, got.data(), 1);
        for (size_t i = 0; i < got.size(); ++i) {
            ASSERT_FALSE(std::isnan(want[i])) << "pixel " << i;
            ASSERT_EQ(got[i], want[i]) << "pixel " << i % size_t(w) << "," << i / size_t(w);
        }
    }
}

// The encoder's per-triangle work runs on threads when one candidate has the
// machine: every triangle once, the same sums and sharp edges as on one.
TEST(Raster, TriangleRunsCoverEachTriangleOnceAndGiveTheSameSums) {
    const int w = 300, h = 200;  // above the area where runs go on threads
    TriMesh m = some_mesh(w, h, 900, 5);
    for (int threads : {1, 2, 3, 7}) {
        std::vector<int> seen(m.tris.size(), 0);
        for_each_triangle_run(m, threads, [&](size_t first, size_t last) {
            for (size_t t = first; t < last; ++t) ++seen[t];
        });
        for (size_t t = 0; t < seen.size(); ++t) ASSERT_EQ(seen[t], 1) << "triangle " << t << ", " << threads << " threads";
    }
    // A run's exception reaches the caller (after every thread is joined).
    EXPECT_THROW(for_each_triangle_run(m, 2, [&](size_t first, size_t) {
                     if (first > 0) throw std::bad_alloc();
                 }),
                 std::bad_alloc);
    Image img = gtri_test::make_image(w, h, 2, [](int x, int y, int c) {
        return float((x - 150) * (x - 150) + (y - 90) * (y - 90) < 3600 ? 0.7 + 0.1 * c : 0.1 + 0.002 * x);
    });
    const std::vector<const float*> planes = {img.data.data(), img.data.data() + size_t(w) * h};
    // (make_image is interleaved; any two planes of w x h floats will do.)
    const PlaneMoments moments(planes, w, h);
    const SplineSums one = spline_sums(m, moments, 1);
    const std::vector<uint8_t> sharp_one = choose_sharp_edges(m, moments, 0.05, 1);
    EXPECT_TRUE(std::any_of(sharp_one.begin(), sharp_one.end(), [](uint8_t b) { return b != 0; }));
    for (int threads : {2, 3}) {
        const SplineSums many = spline_sums(m, moments, threads);
        EXPECT_TRUE(many.M == one.M) << threads << " threads";
        EXPECT_TRUE(many.L == one.L) << threads << " threads";
        EXPECT_EQ(choose_sharp_edges(m, moments, 0.05, threads), sharp_one) << threads << " threads";
    }
}

// The error-driven sampling ranks triangles by their squared error from the
// fit's sums (sum f^2 - 2 a.L + a^T M a): the same as summing over the
// triangle's pixels, with and without sharp edges' wedges.
TEST(Spline, TriangleErrorFromSumsMatchesThePixels) {
    const int w = 120, h = 90;
    TriMesh m = some_mesh(w, h, 150, 9);
    Image img = gtri_test::make_image(w, h, 2, [](int x, int y, int c) {
        return float((x - 60) * (x - 60) + (y - 40) * (y - 40) < 900 ? 0.8 - 0.2 * c : 0.1 + 0.003 * x + 0.001 * y * c);
    });
    std::vector<float> p0(size_t(w) * h), p1(size_t(w) * h);
    for (size_t i = 0; i < p0.size(); ++i) {
        p0[i] = img.data[2 * i];
        p1[i] = img.data[2 * i + 1];
    }
    const std::vector<const float*> planes = {p0.data(), p1.data()};
    const PlaneMoments moments(planes, w, h);
    const SplineSums sums = spline_sums(m, moments, 1, true);
    ASSERT_EQ(sums.F2.size(), m.tris.size() * 2);
    const SplineSums plain = spline_sums(m, moments, 1);
    EXPECT_TRUE(plain.M == sums.M && plain.L == sums.L);
    for (bool sharp : {false, true}) {
        const Wedges wedges = build_wedges(m, sharp ? choose_sharp_edges(m, moments, 0.05, 1) : std::vector<uint8_t>());
        std::vector<std::vector<double>> a;
        ASSERT_TRUE(fit_spline(m, wedges, sums, w, h, planes, a));
        // Perturbed values: a generic spline, not only the optimum.
        for (auto& ch : a)
            for (size_t i = 0; i < ch.size(); ++i) ch[i] += 0.01 * double(int(i % 7) - 3);
        double total = 0;
        for (size_t t = 0; t < m.tris.size(); ++t) {
            const auto& T = wedges.corner[t];
            double direct = 0;
            raster_triangle(m, int(t), w, [&](size_t p, double b0, double b1, double b2) {
                for (int c = 0; c < 2; ++c) {
                    const auto& v = a[size_t(c)];
                    const double d = planes[size_t(c)][p] - (b0 * v[size_t(T[0])] + b1 * v[size_t(T[1])] + b2 * v[size_t(T[2])]);
                    direct += d * d;
                }
            });
            ASSERT_NEAR(triangle_sse(sums, t, T, a), direct, 1e-9 * (1.0 + direct)) << "triangle " << t;
            total += direct;
        }
        EXPECT_GT(total, 0.1);
    }
}

// The adaptive fit's flips reach their target mesh through the flip rounds,
// its triangles stored in another order: the target's sums carry over.
TEST(Spline, SumsCarryOverToTheSameTrianglesInAnotherOrder) {
    const int w = 90, h = 70;
    TriMesh dt = some_mesh(w, h, 120, 13);
    TriMesh target = dt;
    for (size_t t = 0, made = 0; t < target.tris.size() && made < 20; t += 7)
        if (target.can_flip(int(t), 1)) {
            target.flip(int(t), 1);
            ++made;
        }
    TriMesh reached = dt;
    FlipRounds rounds;
    ASSERT_GT(plan_flip_rounds(reached, target, rounds, FlipVisit::ChangedEdges), 0u);
    ASSERT_NE(reached.tris, target.tris);  // (otherwise nothing is tested)
    Image img = gtri_test::make_image(w, h, 1, [](int x, int y, int) { return float(0.5 + 0.4 * std::sin(0.2 * x + 0.1 * y)); });
    const PlaneMoments moments({img.plane(0)}, w, h);
    const SplineSums from = spline_sums(target, moments, 1, true), fresh = spline_sums(reached, moments, 1, true);
    SplineSums carried;
    ASSERT_TRUE(carry_sums(target, from, reached, carried));
    ASSERT_EQ(carried.M.size(), fresh.M.size());
    for (size_t t = 0; t < fresh.M.size(); ++t) {
        for (int k = 0; k < 6; ++k) ASSERT_NEAR(carried.M[t][size_t(k)], fresh.M[t][size_t(k)], 1e-9) << t;
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(carried.L[t * 3 + size_t(k)], fresh.L[t * 3 + size_t(k)], 1e-9) << t;
        ASSERT_NEAR(carried.F2[t], fresh.F2[t], 1e-9) << t;
    }
    // Another triangulation of the same points: no carrying over.
    EXPECT_FALSE(carry_sums(dt, spline_sums(dt, moments), target, carried));
}

TEST(Spline, ReproducesAnAffineImage) {
    const int w = 64, h = 48;
    auto f = [](int x, int y, int) { return float(0.1 + 0.004 * x + 0.007 * y); };
    gtri::Image img = gtri_test::make_image(w, h, 1, f);
    TriMesh m = some_mesh(w, h, 60, 3);
    std::vector<std::vector<double>> a;
    ASSERT_TRUE(fit_spline(m, w, h, {img.plane(0)}, a));
    for (size_t v = 0; v < m.vertices.size(); ++v)
        EXPECT_NEAR(a[0][v], f(m.vertices[v][0], m.vertices[v][1], 0), 1e-5);
    std::vector<float> vals(a[0].begin(), a[0].end()), out(size_t(w * h));
    render_plane(m, vals.data(), w, h, out.data());
    for (size_t i = 0; i < out.size(); ++i) EXPECT_NEAR(out[i], img.plane(0)[i], 1e-5);
}

// Past four channels the fit factorises its matrix once for all of them
// (spd_solver.h); each channel's coefficients are those it gets alone, by
// conjugate gradients.
TEST(Spline, ManyChannelsFitAsEachDoesAlone) {
    const int w = 72, h = 56, nc = 9;
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    gtri::Image img = gtri_test::make_image(w, h, nc, [&](int x, int y, int c) {
        return float(std::sin(0.1 * x * (c + 1)) * 0.3 + 0.002 * y * c) + 0.1f * u(rng);
    });
    TriMesh m = some_mesh(w, h, 150, 8);
    std::vector<const float*> planes;
    for (int c = 0; c < nc; ++c) planes.push_back(img.plane(c));
    std::vector<std::vector<double>> all;
    ASSERT_TRUE(fit_spline(m, w, h, planes, all));
    ASSERT_EQ(all.size(), size_t(nc));
    for (int c = 0; c < nc; ++c) {
        std::vector<std::vector<double>> one;
        ASSERT_TRUE(fit_spline(m, w, h, {img.plane(c)}, one));
        for (size_t v = 0; v < m.vertices.size(); ++v) ASSERT_NEAR(all[size_t(c)][v], one[0][v], 1e-7) << c << " " << v;
    }
}

TEST(Spline, AffineImageSurvivesTheCodecUpToQuantisation) {
    const int w = 80, h = 60;
    gtri::Image img = gtri_test::make_image(w, h, 1, [](int x, int y, int) { return float(0.05 + 0.009 * x + 0.004 * y); });
    EncodeInput in;
    in.image = &img;
    EncodeParams p;
    p.vertices = 30;
    p.quality = 100;  // finest step of the quality scale: 2^-12
    std::vector<uint8_t> file;
    ASSERT_TRUE(encode(in, p, file));
    gtri::Image out;
    FileInfo info;
    ASSERT_TRUE(decode(file.data(), file.size(), out, info));
    double maxerr = 0;
    for (size_t i = 0; i < out.data.size(); ++i) maxerr = std::max(maxerr, double(std::abs(out.data[i] - img.data[i])));
    // The quantiser rounds each value down or up (quantizer.h): within one
    // step of the exact fit.
    EXPECT_LE(maxerr, std::exp2(-12) + 1e-5);
}

// The row prefix sums give every run's sums of f, k f and f^2 as a loop over
// its pixels would (three channels, runs anywhere in a row, empty ones too),
// and an affine function's squared error over the run in closed form.
TEST(PlaneMoments, RunSumsMatchTheirPixels) {
    const int w = 97, h = 13;
    std::mt19937 rng(5);
    std::vector<std::vector<float>> data(3, std::vector<float>(size_t(w) * h));
    for (auto& plane : data)
        for (float& v : plane) v = float(rng() % 1000) / 999.0f;
    const std::vector<const float*> planes = {data[0].data(), data[1].data(), data[2].data()};
    const PlaneMoments moments(planes, w, h);
    EXPECT_EQ(moments.channels(), 3u);
    for (int trial = 0; trial < 3000; ++trial) {
        const int y = int(rng() % unsigned(h)), x0 = int(rng() % unsigned(w));
        const int n = int(rng() % unsigned(w - x0 + 1));
        const size_t c = rng() % 3;
        const double s0 = double(int(rng() % 200) - 100) / 50.0, g = double(int(rng() % 200) - 100) / 2000.0;
        double f = 0, kf = 0, ff = 0, sse = 0;
        for (int k = 0; k < n; ++k) {
            const double v = planes[c][size_t(y) * w + size_t(x0 + k)];
            f += v;
            kf += k * v;
            ff += v * v;
            sse += (v - (s0 + g * k)) * (v - (s0 + g * k));
        }
        const PlaneMoments::Run r = moments.run(c, y, x0, n);
        ASSERT_NEAR(r.f, f, 1e-9) << y << " " << x0 << " " << n;
        ASSERT_NEAR(r.kf, kf, 1e-8) << y << " " << x0 << " " << n;
        ASSERT_NEAR(r.ff, ff, 1e-9) << y << " " << x0 << " " << n;
        ASSERT_NEAR(run_affine_sse(r, n, s0, g), sse, 1e-8 * (1.0 + sse));
    }
}
