#include <gtest/gtest.h>

#include <algorithm>
#include <OpenImageIO/imageio.h>

#include <cmath>

#include "geodesic/coarse_seeds.h"
#include "geodesic/corner_seeds.h"
#include "common/delaunay.h"
#include "geodesic/meshing.h"
#include "geodesic/metric.h"
#include "common/raster.h"
#include "enc/spline_fit.h"
#include "test_util.h"
#include "enc/vertex_relocation.h"
#include "format/wedges.h"

using namespace gtri;

#ifndef GTRI_TESTIMAGES
#error "GTRI_TESTIMAGES must name the testimages directory"
#endif

namespace {
bool load(const std::string& name, Image& img) { return gtri_test::load_test_image(name, img); }

void expect_valid(const TriMesh& m, int w, int h, const std::string& what) {
    EXPECT_TRUE(m.is_valid_rectangle_triangulation(w, h)) << what;
    // Euler for a triangulated disc.
    size_t edges2 = 0;
    TriMesh c = m;
    ASSERT_TRUE(c.build_adjacency()) << what;
    for (const auto& n : c.nbr)
        for (int k = 0; k < 3; ++k) edges2 += n[size_t(k)] < 0 ? 2 : 1;
    EXPECT_EQ(long(m.vertices.size()) - long(edges2 / 2) + long(m.tris.size()), 1) << what;
    std::vector<uint8_t> hits;
    pixel_owners(c, w, h, &hits);
    size_t bad = 0;
    for (uint8_t x : hits) bad += x != 1;
    EXPECT_EQ(bad, 0u) << what << ": pixels not covered exactly once";
}
}  // namespace

TEST(Meshing, ValidTriangulationOnEveryCorpusImage) {
    const char* names[] = {"aloe_depth.png", "astronaut.png", "camera.png", "chessboard_rgb16.png", "coffee.png",
                           "horse.png", "logo.png", "ml.png", "moon.png", "phantom.png", "pic5.png", "pic6.png",
                           "smarties.png"};
    // The codec's geodesic default (the paper's 0.75 measured 35 of 39
    // fallbacks, all meshes valid).
    for (double alpha : {1.5}) {
        int fallbacks = 0, meshes = 0;
        for (const char* name : names) {
            Image img;
            ASSERT_TRUE(load(name, img)) << name;
            std::vector<const float*> planes;
            for (int c = 0; c < img.channels; ++c) planes.push_back(img.plane(c));
            FarthestPointMesher fpm(make_metric(planes, img.width, img.height, codec_metric_params(alpha)));
            fpm.sample(5000);
            for (int n : {200, 1000, 5000}) {
                MeshingResult r = fpm.mesh_exact(n);
                EXPECT_EQ(int(r.mesh.vertices.size()), std::min(n, img.width * img.height)) << name;
                expect_valid(r.mesh, img.width, img.height,
                             std::string(name) + " at " + std::to_string(n) + ", alpha " + std::to_string(alpha));
                fallbacks += r.fallback;
                ++meshes;
            }
        }
        std::printf("meshing fallbacks at alpha %.2f: %d of %d meshes\n", alpha, fallbacks, meshes);
    }
}

TEST(Meshing, FewerFarthestPointsAreAPrefixOfMore) {
    // The encoder draws the adaptive meshes' seeds once, as many as the
    // densest candidate needs, and gives the others a prefix: that is only
    // the same as drawing fewer if the sampling is greedy all the way.
    Image img = gtri_test::disc_image(96, 80);
    std::vector<int32_t> few, many;
    {
        FarthestPointMesher fpm(make_metric({img.plane(0)}, 96, 80, codec_metric_params(0.75)));
        fpm.sample(37);
        few = fpm.samples();
    }
    {
        FarthestPointMesher fpm(make_metric({img.plane(0)}, 96, 80, codec_metric_params(0.75)));
        fpm.sample(150);
        many = fpm.samples();
    }
    ASSERT_EQ(few.size(), 37u);
    ASSERT_EQ(many.size(), 150u);
    EXPECT_TRUE(std::equal(few.begin(), few.end(), many.begin()));
}

TEST(Meshing, TrianglesAlongAnObliqueEdgeAreThinAndAligned) {
    const int n = 160;
    const double angle = 30.0;
    Image img = gtri_test::oblique_edge_image(n, n, angle);
    FarthestPointMesher fpm(make_metric({img.plane(0)}, n, n, codec_metric_params(0.75)));
    const int nv = 40;
    fpm.sample(nv);
    MeshingResult r = fpm.mesh_exact(nv);
    expect_valid(r.mesh, n, n, "oblique edge");
    const double a = angle * M_PI / 180.0, ex = std::cos(a), ey = std::sin(a);
    double aspect_sum = 0, angle_sum = 0;
    int count = 0;
    for (const auto& T : r.mesh.tris) {
        const Point& A = r.mesh.vertices[size_t(T[0])];
        const Point& B = r.mesh.vertices[size_t(T[1])];
        const Point& C = r.mesh.vertices[size_t(T[2])];
        double cx = (A[0] + B[0] + C[0]) / 3.0, cy = (A[1] + B[1] + C[1]) / 3.0;
        double dist = std::abs((cx - n / 2.0) * -ey + (cy - n / 2.0) * ex);
        if (dist > 3.0) continue;
        // Longest edge and the width across it.
        const Point* P[3] = {&A, &B, &C};
        double best = 0, dx = 0, dy = 0;
        for (int k = 0; k < 3; ++k) {
            double ux = (*P[(k + 1) % 3])[0] - (*P[k])[0], uy = (*P[(k + 1) % 3])[1] - (*P[k])[1];
            if (ux * ux + uy * uy > best) { best = ux * ux + uy * uy; dx = ux; dy = uy; }
        }
        double area = 0.5 * double(orient(A, B, C));
        aspect_sum += best / (2.0 * area);  // length / width
        double cosang = std::abs(dx * ex + dy * ey) / std::sqrt(best);
        angle_sum += std::acos(std::min(1.0, cosang)) * 180.0 / M_PI;
        ++count;
    }
    ASSERT_GE(count, 10);
    const double mean_aspect = aspect_sum / count, mean_angle = angle_sum / count;
    std::printf("oblique edge: %d triangles within 3 px, mean length/width %.2f, mean angle to the edge %.1f deg\n",
                count, mean_aspect, mean_angle);
    EXPECT_GE(mean_aspect, 3.0);
    EXPECT_LE(mean_angle, 15.0);
}

TEST(Meshing, GeodesicMeshBeatsTheDelaunayMeshOfTheSameSamples) {
    // The paper's Fig. 3, through the codec at the finest quantiser steps.
    for (const char* name : {"camera.png", "phantom.png"}) {
        Image img;
        ASSERT_TRUE(load(name, img));
        for (int n : {500, 1000, 2000}) {
            double psnr[2];
            std::vector<std::array<int32_t, 2>> vertices[2];
            for (int mode = 0; mode < 2; ++mode) {
                EncodeInput in;
                in.image = &img;
                EncodeParams p;
                p.vertices = n;
                p.quality = 100;
                p.mesh = mode == 0 ? MeshMode::Geodesic : MeshMode::Delaunay;
                p.edges = false;  // the paper's continuous spline
                std::vector<uint8_t> file;
                EncodeStats st;
                ASSERT_TRUE(encode(in, p, file, &st));
                Image out;
                FileInfo info;
                Mesh mesh;
                ASSERT_TRUE(decode(file.data(), file.size(), out, info, &mesh));
                EXPECT_EQ(mesh.triangles, st.mesh.triangles) << name;
                EXPECT_EQ(info.vertices, uint32_t(n));
                if (mode == 0) {
                    EXPECT_GT(st.flips, 0u);
                }
                psnr[mode] = gtri_test::psnr(out, img);
                vertices[mode] = mesh.vertices;
                std::sort(vertices[mode].begin(), vertices[mode].end());
            }
            // Both are the paper's samples: `gtri:mesh geodesic` relocates no vertex.
            EXPECT_EQ(vertices[0], vertices[1]) << name << " at " << n;
            std::printf("%s %d vertices: geodesic %.2f dB, delaunay %.2f dB\n", name, n, psnr[0], psnr[1]);
            EXPECT_GT(psnr[0], psnr[1]) << name << " at " << n;
        }
    }
}

TEST(Meshing, AnImageTheAdaptiveMeshFitsExactlyIsCodedExactlyWhenTheRateAllows) {
    // The middle of phantom (160 x 160): constant ellipses with staircase
    // outlines. The error-driven sampling stops when its fit is exact; the
    // file must hold that exact fit: the sampling must check it on the
    // file's triangulation of the pixel grid's many co-circular points (the
    // canonical order's; without that check: 62 dB), and the rate search must
    // try every sample. The file then stays below the target: nothing is
    // left to spend bits on. (Exact as the 8-bit file is read: the encoder
    // measures its trials so, and may keep a smaller file whose float
    // values are off by less than half a level.)
    Image full, img;
    ASSERT_TRUE(load("phantom.png", full));
    img.resize(160, 160, 1);
    for (int y = 0; y < 160; ++y)
        for (int x = 0; x < 160; ++x)
            img.plane(0)[size_t(y) * 160 + size_t(x)] = full.plane(0)[size_t(y + 120) * size_t(full.width) + size_t(x + 120)];
    EncodeInput in;
    in.image = &img;
    EncodeParams p;
    p.mesh = MeshMode::Adaptive;
    p.edges = false;
    p.target_bpp = 1.5;
    std::vector<uint8_t> file;
    ASSERT_TRUE(encode(in, p, file));
    EXPECT_LE(file.size(), size_t(1.5 * 160 * 160 / 8));
    Image out;
    FileInfo info;
    ASSERT_TRUE(decode(file.data(), file.size(), out, info));
    EXPECT_GT(gtri_test::psnr_8bit(out, img), 90.0);
}

TEST(CoarseSeeds, CoarseGridSeedsAreDistinctPixelsCornersFirstAndFollowTheMetric) {
    // Odd and even sizes; a disc whose border the metric makes dense; the
    // half grid and the quarter grid (huge images).
    for (int factor : {2, 4})
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{97, 64}, {64, 97}, {120, 90}}) {
        const Image img = gtri_test::disc_image(w, h);
        std::vector<const float*> planes{img.plane(0)};
        const int count = 200;
        const std::vector<int32_t> seeds = factor == 2 ? half_resolution_farthest_points(planes, w, h, 0.75, count)
                                                       : coarse_farthest_points(planes, w, h, 0.75, count, factor);
        ASSERT_EQ(int(seeds.size()), count) << w << "x" << h << " factor " << factor;
        const int32_t corners[4] = {0, w - 1, (h - 1) * w, (h - 1) * w + w - 1};
        EXPECT_EQ(std::vector<int32_t>(seeds.begin(), seeds.begin() + 4),
                  (std::vector<int32_t>{corners[0], corners[1], corners[2], corners[3]}))
            << w << "x" << h;
        std::vector<int32_t> sorted = seeds;
        std::sort(sorted.begin(), sorted.end());
        EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << "a pixel twice";
        EXPECT_GE(sorted.front(), 0);
        EXPECT_LT(sorted.back(), w * h);
        // More seeds near the disc's edge (large gradient) than in the same
        // area of flat background: the metric is there.
        double grad_seeds = 0, flat_seeds = 0, grad_px = 0, flat_px = 0;
        std::vector<char> is_seed(size_t(w) * h, 0);
        for (int32_t p : seeds) is_seed[size_t(p)] = 1;
        for (int y = 1; y + 1 < h; ++y)
            for (int x = 1; x + 1 < w; ++x) {
                const float* P = img.plane(0);
                const double g = std::abs(P[y * w + x + 1] - P[y * w + x - 1]) + std::abs(P[(y + 1) * w + x] - P[(y - 1) * w + x]);
                (g > 0.1 ? grad_px : flat_px) += 1;
                (g > 0.1 ? grad_seeds : flat_seeds) += is_seed[size_t(y) * w + x];
            }
        ASSERT_GT(grad_px, 0);
        EXPECT_GT(grad_seeds / grad_px, 2.0 * flat_seeds / flat_px) << w << "x" << h << " factor " << factor;
    }
    // Too small a half grid: nothing (the caller draws on the full grid).
    const Image tiny = gtri_test::disc_image(3, 40);
    EXPECT_TRUE(half_resolution_farthest_points({tiny.plane(0)}, 3, 40, 0.75, 8).size() == 8);
    const Image line = gtri_test::disc_image(2, 40);
    EXPECT_TRUE(half_resolution_farthest_points({line.plane(0)}, 2, 40, 0.75, 8).empty());
    EXPECT_TRUE(half_resolution_farthest_points({tiny.plane(0)}, 3, 40, 0.75, 41).empty());
    EXPECT_TRUE(coarse_farthest_points({tiny.plane(0)}, 3, 40, 0.75, 8, 4).empty());  // one column of cells
    const Image narrow = gtri_test::disc_image(5, 40);
    EXPECT_TRUE(coarse_farthest_points({narrow.plane(0)}, 5, 40, 0.75, 8, 4).size() == 8);
}

// A quadrilateral on a flat background: its four corners are the strongest
// corner points (within the tensor's smoothing, 2 px); weaker ones may follow
// on its sides (where a side crosses pixel columns), never in the flat parts;
// the geodesic sampling inserts them right after the image corners.
TEST(CornerSeeds, PolygonCornersComeFirstAndNothingOffTheOutline) {
    const int w = 90, h = 70;
    // Convex quadrilateral, corners off the pixel grid.
    const double X[4] = {20.3, 71.2, 63.7, 14.6}, Y[4] = {12.4, 20.1, 57.3, 50.8};
    auto side = [&](int k, double x, double y) {  // signed distance to side k, positive inside
        const int j = (k + 1) % 4;
        const double dx = X[j] - X[k], dy = Y[j] - Y[k];
        return (dx * (y - Y[k]) - dy * (x - X[k])) / std::hypot(dx, dy);
    };
    auto inside = [&](double x, double y) {
        for (int k = 0; k < 4; ++k)
            if (side(k, x, y) < 0) return false;
        return true;
    };
    // 16 x 16 supersampled, so the sides are anti-aliased as in a real image.
    Image img = gtri_test::make_image(w, h, 1, [&](int x, int y, int) {
        int n = 0;
        for (int i = 0; i < 16; ++i)
            for (int j = 0; j < 16; ++j) n += inside(x - 0.46875 + 0.0625 * i, y - 0.46875 + 0.0625 * j);
        return float(0.2 + 0.6 * n / 256.0);
    });
    const std::vector<int32_t> all = corner_points({img.plane(0)}, w, h, 50);
    ASSERT_GE(all.size(), 4u);
    const std::vector<int32_t> c = corner_points({img.plane(0)}, w, h, 4);
    ASSERT_EQ(c, std::vector<int32_t>(all.begin(), all.begin() + 4));
    std::vector<int> matched(4, 0);
    for (int32_t p : c) {
        const double px = p % w, py = p / w;
        int best = -1;
        for (int k = 0; k < 4; ++k)
            if (std::hypot(px - X[k], py - Y[k]) <= 2.0) best = k;
        ASSERT_GE(best, 0) << "corner point (" << px << ", " << py << ") is no polygon corner";
        ++matched[size_t(best)];
    }
    EXPECT_EQ(matched, std::vector<int>(4, 1));
    for (int32_t p : all) {
        double d = 1e9;
        for (int k = 0; k < 4; ++k) d = std::min(d, std::fabs(side(k, p % w, p / w)));
        EXPECT_LE(d, 1.5) << "corner point (" << p % w << ", " << p / w << ") off the outline";
    }
    Image flat = gtri_test::make_image(w, h, 1, [](int, int, int) { return 0.5f; });
    EXPECT_TRUE(corner_points({flat.plane(0)}, w, h, 50).empty());

    FarthestPointMesher fpm(make_metric({img.plane(0)}, w, h, codec_metric_params(1.0)));
    fpm.sample(40, c);
    ASSERT_EQ(fpm.samples().size(), 40u);
    EXPECT_EQ(std::vector<int32_t>(fpm.samples().begin() + 4, fpm.samples().begin() + 8), c);
    EXPECT_TRUE(fpm.mesh(40).mesh.is_valid_rectangle_triangulation(w, h));
}

TEST(VertexRelocation, AVertexMovesToWhereItsStarFitsTheImageExactly) {
    // The image is the hat function of the centre of a 21 x 21 square's
    // four-triangle fan: exact with the vertex at (10, 10) and value 1. The
    // vertex starts two pixels off, every value 0: the moves (one pixel at a
    // time, the value at its best for each position) must take it there,
    // keep the connectivity and leave the corners where they are.
    const int w = 21, h = 21;
    std::vector<float> plane(size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            plane[size_t(y) * w + size_t(x)] = float(1.0 - std::max(std::abs(x - 10), std::abs(y - 10)) / 10.0);
    TriMesh mesh;
    ASSERT_TRUE(delaunay_triangulate({{0, 0}, {20, 0}, {0, 20}, {20, 20}, {12, 8}}, mesh));
    ASSERT_EQ(mesh.tris.size(), 4u);
    const auto before = mesh.canonical_triangles();
    int centre = -1;
    for (size_t v = 0; v < mesh.vertices.size(); ++v)
        if (mesh.vertices[v] == Point{12, 8}) centre = int(v);
    ASSERT_GE(centre, 0);
    std::vector<std::vector<double>> values(1, std::vector<double>(mesh.vertices.size(), 0.0));
    const std::vector<Point> corners_before = mesh.vertices;
    EXPECT_EQ(relocate_vertices(mesh, PlaneMoments({plane.data()}, w, h), values, 2, 3, 0.0), 2u);
    EXPECT_EQ(mesh.vertices[size_t(centre)], (Point{10, 10}));
    EXPECT_NEAR(values[0][size_t(centre)], 1.0, 1e-6);  // (float pixels)
    for (size_t v = 0; v < mesh.vertices.size(); ++v)
        if (int(v) != centre) {
            EXPECT_EQ(mesh.vertices[v], corners_before[v]);
        }
    EXPECT_EQ(mesh.canonical_triangles(), before);
    EXPECT_TRUE(mesh.is_valid_rectangle_triangulation(w, h));
    // Asked for a gain no move can give, nothing moves.
    TriMesh again;
    ASSERT_TRUE(delaunay_triangulate({{0, 0}, {20, 0}, {0, 20}, {20, 20}, {12, 8}}, again));
    std::vector<std::vector<double>> zero(1, std::vector<double>(again.vertices.size(), 0.0));
    EXPECT_EQ(relocate_vertices(again, PlaneMoments({plane.data()}, w, h), zero, 2, 3, 1.0), 0u);
}

TEST(VertexRelocation, AStarThatFitsToRoundingStays) {
    // A flat image with noise far below any quantiser step (1e-6): every
    // move would lower the star's error by some fraction, none by anything
    // that matters. Nothing moves, even when every gain is taken.
    const int w = 21, h = 21;
    std::vector<float> plane(size_t(w) * h);
    for (size_t i = 0; i < plane.size(); ++i) plane[i] = float(0.5 + 1e-6 * double((i * 7919) % 13) / 13.0);
    TriMesh mesh;
    ASSERT_TRUE(delaunay_triangulate({{0, 0}, {20, 0}, {0, 20}, {20, 20}, {12, 8}, {6, 14}}, mesh));
    std::vector<std::vector<double>> values(1, std::vector<double>(mesh.vertices.size(), 0.5));
    EXPECT_EQ(relocate_vertices(mesh, PlaneMoments({plane.data()}, w, h), values, 2, 3, 0.0), 0u);
    // The same with a visible bump near a vertex: it moves.
    plane[size_t(9) * w + 13] += 0.25f;
    EXPECT_GT(relocate_vertices(mesh, PlaneMoments({plane.data()}, w, h), values, 2, 3, 0.0), 0u);
}

TEST(VertexRelocation, WithSharpEdgesAVertexMovesOntoTheStepTheyFollow) {
    // A step at x = 10 (0 left, 1 right, 0.5 on the line) and a chain of
    // sharp edges from the border vertex (10, 0) through an interior vertex
    // to (10, 20). The interior vertex starts three pixels right of the step:
    // judged on the spline with its jumps, it must move onto the step, and
    // its two wedges keep their own values, one each side.
    const int w = 21, h = 21;
    std::vector<float> plane(size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) plane[size_t(y) * w + size_t(x)] = x < 10 ? 0.0f : x > 10 ? 1.0f : 0.5f;
    TriMesh mesh;
    ASSERT_TRUE(delaunay_triangulate({{0, 0}, {20, 0}, {0, 20}, {20, 20}, {10, 0}, {10, 20}, {13, 10}}, mesh));
    auto index_of = [&](const Point& p) {
        for (size_t v = 0; v < mesh.vertices.size(); ++v)
            if (mesh.vertices[v] == p) return int32_t(v);
        return int32_t(-1);
    };
    const int32_t top = index_of({10, 0}), bottom = index_of({10, 20}), inner = index_of({13, 10});
    const std::vector<Edge> edges = interior_edges(mesh);
    std::vector<uint8_t> sharp(edges.size(), 0);
    int chain = 0;
    for (size_t e = 0; e < edges.size(); ++e)
        for (int32_t end : {top, bottom})
            if (edges[e] == Edge{std::min(end, inner), std::max(end, inner)}) sharp[e] = 1, ++chain;
    ASSERT_EQ(chain, 2);
    const Wedges wedges = build_wedges(mesh, sharp);
    std::vector<std::vector<double>> values;
    ASSERT_TRUE(fit_spline(mesh, wedges, w, h, {plane.data()}, values));
    const PlaneMoments moments({plane.data()}, w, h);
    EXPECT_GT(relocate_vertices(mesh, moments, values, 4, 3, 0.0, 0, &wedges), 0u);
    // (Within a pixel: the line's pixels, 0.5, fit neither side, and the
    // star's error counts the pixels on its edges in both triangles.)
    const Point moved = mesh.vertices[size_t(inner)];
    EXPECT_LE(std::abs(moved[0] - 10), 1) << moved[0] << ", " << moved[1];
    EXPECT_TRUE(moved[1] > 0 && moved[1] < 20);
    double lo = 1e9, hi = -1e9;
    for (size_t t = 0; t < mesh.tris.size(); ++t)
        for (int k = 0; k < 3; ++k)
            if (mesh.tris[t][size_t(k)] == inner) {
                const double v = values[0][size_t(wedges.corner[t][size_t(k)])];
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
    EXPECT_LT(lo, 0.35);
    EXPECT_GT(hi, 0.95);
    EXPECT_TRUE(mesh.is_valid_rectangle_triangulation(w, h));

    // Wedges without a sharp edge are the smooth spline: the same moves
    // and values as without wedges, to the last bit.
    TriMesh a, b;
    ASSERT_TRUE(delaunay_triangulate({{0, 0}, {20, 0}, {0, 20}, {20, 20}, {13, 7}, {6, 12}}, a));
    b = a;
    std::vector<std::vector<double>> va(1, std::vector<double>(a.vertices.size(), 0.3)), vb = va;
    const Wedges none = build_wedges(b, {});
    const size_t moves = relocate_vertices(a, moments, va, 2, 3, 0.0);
    EXPECT_GT(moves, 0u);
    EXPECT_EQ(relocate_vertices(b, moments, vb, 2, 3, 0.0, 0, &none), moves);
    EXPECT_EQ(a.vertices, b.vertices);
    EXPECT_EQ(va, vb);
}
