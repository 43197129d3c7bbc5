// The structure stage (enc/structure.h), the constrained Delaunay
// triangulation of its segments (common/constrained_delaunay.h), the flip
// rounds that carry such a mesh in a file, and the structure candidate's
// meshes, which keep the segments as edges.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "common/constrained_delaunay.h"
#include "common/delaunay.h"
#include "common/morton.h"
#include "common/raster.h"
#include "enc/candidate_encoder.h"
#include "enc/candidate_setup.h"
#include "enc/coded_image.h"
#include "enc/fit_builder.h"
#include "enc/structure.h"
#include "format/container.h"
#include "format/flip_coder.h"
#include "format/range_coder.h"
#include "test_util.h"

using namespace gtri;

namespace {

// A convex polygon (corners counter-clockwise on screen) drawn with 8 x 8
// sub-samples a pixel: the anti-aliased drawing the stage must see through.
Image polygon_image(int w, int h, const std::vector<std::array<double, 2>>& corners, float inside, float outside) {
    auto holds = [&](double x, double y) {
        for (size_t k = 0; k < corners.size(); ++k) {
            const auto& a = corners[k];
            const auto& b = corners[(k + 1) % corners.size()];
            if ((b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]) < 0) return false;
        }
        return true;
    };
    return gtri_test::make_image(w, h, 1, [&](int x, int y, int) {
        int in = 0;
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i) in += holds(x - 0.4375 + i / 8.0, y - 0.4375 + j / 8.0);
        return float(outside + (inside - outside) * in / 64.0);
    });
}

Structure structure_of(const Image& img) {
    const std::vector<const float*> planes{img.plane(0)};
    return find_structure(planes, img.width, img.height, StructureParams());
}

double distance_to_segment(const std::array<double, 2>& p, const std::array<double, 2>& a,
                           const std::array<double, 2>& b) {
    const double vx = b[0] - a[0], vy = b[1] - a[1];
    const double t = std::clamp(((p[0] - a[0]) * vx + (p[1] - a[1]) * vy) / (vx * vx + vy * vy), 0.0, 1.0);
    return std::hypot(p[0] - a[0] - t * vx, p[1] - a[1] - t * vy);
}

// Is (a, b) an edge of the mesh?
bool has_edge(const TriMesh& m, int32_t a, int32_t b) {
    int t, i;
    return m.find_edge(a, b, t, i);
}

// Does every segment come out as an edge of the constrained triangulation?
void expect_constrained(const std::vector<Point>& points, const std::vector<std::array<int32_t, 2>>& segments) {
    TriMesh cdt;
    ASSERT_TRUE(constrained_delaunay_triangulate(points, segments, cdt));
    for (const auto& s : segments) EXPECT_TRUE(has_edge(cdt, s[0], s[1])) << s[0] << "-" << s[1];
}

}  // namespace

// A rotated quadrilateral, anti-aliased: its corners come out as points
// (within a pixel and a half: the stage puts them on the pixel lattice),
// its sides as a few segments, each on a side.
TEST(Structure, FindsAPolygonsCornersAndSides) {
    const std::vector<std::array<double, 2>> corners = {{40.3, 30.6}, {150.2, 52.7}, {131.8, 140.1}, {25.6, 110.4}};
    const Image img = polygon_image(180, 170, corners, 0.8f, 0.2f);
    const Structure s = structure_of(img);
    for (const auto& c : corners) {
        double nearest = 1e9;
        for (const Point& p : s.points) nearest = std::min(nearest, std::hypot(p[0] - c[0], p[1] - c[1]));
        EXPECT_LE(nearest, 1.5) << "corner " << c[0] << "," << c[1];
    }
    EXPECT_GE(s.segments.size(), 4u);
    EXPECT_LE(s.segments.size(), 8u);
    for (const auto& seg : s.segments)
        for (int32_t end : seg) {
            const Point& p = s.points[size_t(end)];
            double d = 1e9;
            for (size_t k = 0; k < corners.size(); ++k)
                d = std::min(d, distance_to_segment({double(p[0]), double(p[1])}, corners[k],
                                                    corners[(k + 1) % corners.size()]));
            EXPECT_LE(d, 1.0);
        }
    expect_constrained(s.points, s.segments);
}

// A rectangle on the pixel grid (a chart's bar) is its four corners and
// four sides, exactly: the chains stop short of the corners and round
// them, and their points scatter there, yet each side's line (fitted to
// the chain's points on a crisp step) puts the corners where the sides
// cross, on the pixel nearest the boundary's corner.
TEST(Structure, ABarOnThePixelGridIsItsFourCornersAndSides) {
    const int w = 120, h = 90;
    const Image img = gtri_test::make_image(w, h, 1, [&](int x, int y, int) {
        return x >= 30 && x <= 79 && y >= 20 && y <= 59 ? 0.8f : 0.2f;
    });
    const Structure s = structure_of(img);
    ASSERT_EQ(s.points.size(), 4u);
    ASSERT_EQ(s.segments.size(), 4u);
    std::vector<Point> sorted = s.points;
    std::sort(sorted.begin(), sorted.end());
    // The boundary's corners are (29.5, 19.5) ... (79.5, 59.5): rounded.
    EXPECT_EQ(sorted, (std::vector<Point>{{30, 20}, {30, 60}, {80, 20}, {80, 60}}));
    for (const auto& seg : s.segments) {
        const Point& a = s.points[size_t(seg[0])];
        const Point& b = s.points[size_t(seg[1])];
        EXPECT_TRUE(a[0] == b[0] || a[1] == b[1]) << "a side along an axis";
    }
    expect_constrained(s.points, s.segments);
}

// A line one pixel wide is one chain along its middle, not two steps.
TEST(Structure, AThinLineIsDrawnAlongItsMiddle) {
    const Image img = gtri_test::make_image(160, 80, 1, [](int x, int y, int) {
        return float(y == 40 && x >= 20 && x <= 140 ? 0.1 : 0.7);
    });
    const Structure s = structure_of(img);
    ASSERT_FALSE(s.segments.empty());
    EXPECT_LE(s.segments.size(), 3u);
    for (const Point& p : s.points) EXPECT_EQ(p[1], 40) << p[0];
}

// A flat image has no structure; a smooth ramp neither (no step).
TEST(Structure, NoStepsNoStructure) {
    EXPECT_TRUE(structure_of(gtri_test::make_image(64, 48, 1, [](int, int, int) { return 0.5f; })).points.empty());
    EXPECT_TRUE(structure_of(gtri_test::make_image(64, 48, 1, [](int x, int y, int) {
                    return float(0.2 + 0.004 * x + 0.002 * y);
                })).segments.empty());
}

// On corpus images: distinct points, segments that a constrained
// triangulation takes as they are (none crosses another or runs through a
// point), in little time (timed in bench/, not here).
TEST(Structure, CorpusSegmentsAreConstraints) {
    for (const char* name : {"pic5.png", "logo.png", "plot.png"}) {
        Image img;
        ASSERT_TRUE(gtri_test::load_test_image(name, img)) << name;
        EncodeInput in;
        in.image = &img;
        in.alpha_channel = img.channels == 4 ? 3 : -1;
        const CodedImage coded(in, false, EncodeParams::Transfer::Auto);
        const Structure s = find_structure(coded.planes, coded.layout.grid_w, coded.layout.grid_h, StructureParams());
        EXPECT_GT(s.segments.size(), 20u) << name;
        std::vector<Point> sorted = s.points;
        std::sort(sorted.begin(), sorted.end());
        EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << name;
        std::vector<Point> with_corners = s.points;
        const int w = coded.layout.grid_w, h = coded.layout.grid_h;
        for (const Point& c : {Point{0, 0}, Point{w - 1, 0}, Point{0, h - 1}, Point{w - 1, h - 1}})
            if (std::find(with_corners.begin(), with_corners.end(), c) == with_corners.end()) with_corners.push_back(c);
        expect_constrained(with_corners, s.segments);
    }
}

TEST(ConstrainedDelaunay, RefusesCrossingAndRepeatedSplitsAtAPoint) {
    const std::vector<Point> pts = {{0, 0}, {10, 0}, {0, 10}, {10, 10}, {5, 5}, {2, 8}};
    TriMesh m;
    std::vector<std::array<int32_t, 2>> constrained;
    EXPECT_FALSE(constrained_delaunay_triangulate({{0, 0}, {10, 0}, {0, 10}, {10, 10}, {3, 1}}, {{0, 3}, {1, 2}}, m))
        << "the diagonals cross at (5, 5), no point";
    EXPECT_FALSE(constrained_delaunay_triangulate(pts, {{1, 1}}, m));           // no segment
    EXPECT_FALSE(constrained_delaunay_triangulate(pts, {{0, 6}}, m));           // no such point
    EXPECT_FALSE(constrained_delaunay_triangulate(pts, {{-1, 2}}, m));
    EXPECT_FALSE(constrained_delaunay_triangulate({{0, 0}, {4, 0}, {0, 4}, {4, 0}}, {}, m));  // repeated
    EXPECT_FALSE(constrained_delaunay_triangulate({{0, 0}, {4, 4}, {8, 8}}, {}, m));          // collinear
    // (0, 0)-(10, 10) runs through (5, 5): its two pieces are the edges.
    ASSERT_TRUE(constrained_delaunay_triangulate(pts, {{0, 3}, {5, 3}}, m, &constrained));
    EXPECT_TRUE(m.is_valid_rectangle_triangulation(11, 11));
    for (const auto& e : std::vector<std::array<int32_t, 2>>{{0, 4}, {4, 3}, {5, 3}}) {
        EXPECT_TRUE(has_edge(m, e[0], e[1]));
        EXPECT_EQ(std::count_if(constrained.begin(), constrained.end(),
                                [&](const std::array<int32_t, 2>& c) {
                                    return (c[0] == e[0] && c[1] == e[1]) || (c[0] == e[1] && c[1] == e[0]);
                                }),
                  1);
    }
    EXPECT_EQ(constrained.size(), 3u);
}

// A file carries a constrained triangulation as flip rounds from the
// Delaunay one: the planner reaches it exactly, through flips onto
// diagonals that are not its edges where a segment crosses many Delaunay
// edges, and the decoder rebuilds it from the coded rounds. Random point
// sets with long random segments.
TEST(ConstrainedDelaunay, FlipRoundsRebuildItFromTheDelaunayTriangulation) {
    for (unsigned seed = 1; seed <= 8; ++seed) {
        std::mt19937 rng(seed);
        const int w = 200, h = 150;
        std::vector<Point> pts = {{0, 0}, {w - 1, 0}, {0, h - 1}, {w - 1, h - 1}};
        std::uniform_int_distribution<int> X(0, w - 1), Y(0, h - 1);
        while (pts.size() < 400) {
            const Point p{X(rng), Y(rng)};
            if (std::find(pts.begin(), pts.end(), p) == pts.end()) pts.push_back(p);
        }
        sort_canonical(pts);
        // Long segments, each kept if the triangulation still takes it.
        std::vector<std::array<int32_t, 2>> segments;
        std::uniform_int_distribution<int> V(0, int(pts.size()) - 1);
        TriMesh cdt;
        for (int tries = 0; tries < 200 && segments.size() < 25; ++tries) {
            const int32_t a = V(rng), b = V(rng);
            const Point &A = pts[size_t(a)], &B = pts[size_t(b)];
            if (a == b || std::hypot(A[0] - B[0], A[1] - B[1]) < 60) continue;
            segments.push_back({a, b});
            if (!constrained_delaunay_triangulate(pts, segments, cdt)) segments.pop_back();
        }
        ASSERT_GE(segments.size(), 10u) << seed;
        std::vector<std::array<int32_t, 2>> constrained;  // (segments through points come in pieces)
        ASSERT_TRUE(constrained_delaunay_triangulate(pts, segments, cdt, &constrained));
        ASSERT_GE(constrained.size(), segments.size());
        TriMesh dt;
        ASSERT_TRUE(delaunay_triangulate(pts, dt));
        ASSERT_NE(dt.canonical_triangles(), cdt.canonical_triangles());
        TriMesh planned = dt;
        FlipRounds rounds;
        // (Without `through` the rounds stop short of it.)
        TriMesh direct = dt;
        plan_flip_rounds(direct, cdt, rounds, flip_visit_for_version(kVersion), false);
        EXPECT_NE(direct.canonical_triangles(), cdt.canonical_triangles()) << "seed " << seed;
        const size_t flips = plan_flip_rounds(planned, cdt, rounds, flip_visit_for_version(kVersion));
        EXPECT_EQ(planned.canonical_triangles(), cdt.canonical_triangles()) << "seed " << seed;
        std::vector<uint8_t> stream;
        {
            RangeEncoder rc(stream);
            TriMesh work = dt;
            ASSERT_TRUE(encode_flip_rounds(rc, work, rounds, flip_visit_for_version(kVersion)));
            rc.finish();
        }
        RangeDecoder rd(stream.data(), stream.size());
        TriMesh decoded = dt;
        size_t decoded_flips = 0;
        ASSERT_TRUE(decode_flip_rounds(rd, decoded, flips + 10, decoded_flips, flip_visit_for_version(kVersion)));
        EXPECT_EQ(decoded_flips, flips);
        EXPECT_EQ(decoded.canonical_triangles(), cdt.canonical_triangles());
        for (const auto& e : constrained) EXPECT_TRUE(has_edge(decoded, e[0], e[1]));
    }
}

// The structure candidate's meshes keep every segment whose ends are among
// their vertices as an edge, through the flips towards the image (which
// never flip one away) and the flip rounds of the file. Without relocation
// exactly; with it (which moves the ends, corners rounded to the wrong
// pixel among them, and the segments with them) nearly all of those whose
// ends stayed.
TEST(StructureCandidate, ItsMeshesKeepTheSegmentsAsEdges) {
    Image img;
    ASSERT_TRUE(gtri_test::load_test_image("pic5.png", img));
    EncodeInput in;
    in.image = &img;
    EncodeParams p;
    p.mesh = MeshMode::Adaptive;
    p.edges = true;
    CandidateOptions o;
    o.structure = StructureMode::Lines;
    for (bool relocation : {false, true}) {
        CandidateSetup setup(in, p, o);
        ASSERT_GE(setup.relocation_gain, 0.0);
        if (!relocation) setup.relocation_gain = -1.0;
        FitBuilder builder(setup);
        builder.sample(600);
        const int w = setup.layout().grid_w;
        StructureParams sp;
        sp.min_step = p.edge_threshold;
        const Structure s = find_structure(setup.image->planes, w, setup.layout().grid_h, sp);
        ASSERT_GT(s.segments.size(), 50u);
        for (int m : {150, 400, 600}) {
            const std::shared_ptr<Fit> fit = builder.build(m, FitKind::SamplesDelaunay);
            ASSERT_TRUE(fit);
            std::vector<int32_t> vertex_at(size_t(w) * setup.layout().grid_h, -1);
            for (size_t v = 0; v < fit->mesh.vertices.size(); ++v)
                vertex_at[size_t(fit->mesh.vertices[v][1]) * w + size_t(fit->mesh.vertices[v][0])] = int32_t(v);
            std::vector<std::array<int32_t, 2>> segments;
            for (const auto& seg : s.segments) {
                const Point& a = s.points[size_t(seg[0])];
                const Point& b = s.points[size_t(seg[1])];
                const int32_t va = vertex_at[size_t(a[1]) * w + size_t(a[0])];
                const int32_t vb = vertex_at[size_t(b[1]) * w + size_t(b[0])];
                if (va >= 0 && vb >= 0) segments.push_back({va, vb});
            }
            // The segments among its vertices, in pieces where vertices lie on them.
            TriMesh cdt;
            std::vector<std::array<int32_t, 2>> constrained;
            ASSERT_TRUE(constrained_delaunay_triangulate(fit->mesh.vertices, segments, cdt, &constrained));
            size_t edges = 0;
            for (const auto& e : constrained) edges += has_edge(fit->mesh, e[0], e[1]);
            EXPECT_GT(constrained.size(), 20u) << "m " << m;
            if (relocation)
                EXPECT_GE(edges * 10, constrained.size() * 9) << "m " << m << ": " << edges << " of " << constrained.size();
            else
                EXPECT_EQ(edges, constrained.size()) << "m " << m;
        }
    }
}

// A structure candidate's file, decoded: the decoder rebuilds from the
// flip rounds exactly the triangulation the encoder coded (the
// constrained one, its segments as edges, sharp where they paid) and the
// PSNR the encoder measured. pic5 and horse (alpha) at 0.1 bpp.
TEST(StructureCandidate, TheDecoderRebuildsItsMeshFromTheFile) {
    for (const char* name : {"pic5.png", "horse.png"}) {
        Image img;
        ASSERT_TRUE(gtri_test::load_test_image(name, img)) << name;
        EncodeInput in;
        in.image = &img;
        in.alpha_channel = img.channels == 4 ? 3 : -1;
        EncodeParams p;
        p.mesh = MeshMode::Adaptive;
        p.edges = true;
        p.target_bpp = 0.1;
        CandidateOptions o;
        o.structure = StructureMode::Steps;
        CandidateEncoder encoder(in, p, o);
        std::vector<uint8_t> file;
        EncodeStats stats;
        ASSERT_TRUE(encoder.encode(file, &stats)) << name;
        EXPECT_GT(stats.flips, stats.vertices / 2) << name;  // the segments' flips
        Image out;
        FileInfo info;
        Mesh mesh;
        ASSERT_TRUE(decode(file.data(), file.size(), out, info, &mesh)) << name;
        EXPECT_EQ(mesh.vertices, stats.mesh.vertices) << name;
        EXPECT_EQ(mesh.triangles, stats.mesh.triangles) << name;
        EXPECT_EQ(mesh.sharp_edges, stats.mesh.sharp_edges) << name;
        EXPECT_FALSE(mesh.sharp_edges.empty()) << name;
        EXPECT_NEAR(gtri_test::psnr_8bit(out, img), stats.psnr, 0.1) << name;
    }
}
