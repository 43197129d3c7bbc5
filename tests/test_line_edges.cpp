// Line edges (format version 5): their pixels, their coding, and what they buy.
#include <gtest/gtest.h>

#include <random>

#include "format/container.h"
#include "common/delaunay.h"
#include "format/line_edges.h"
#include "format/payload.h"
#include "format/position_coder.h"
#include "test_util.h"
#include "format/wedges.h"

using namespace gtri;

namespace {

TriMesh random_mesh(int w, int h, int n, unsigned seed) {
    TriMesh m = gtri_test::random_delaunay_mesh(w, h, n, seed);
    EXPECT_FALSE(m.tris.empty());
    return m;
}

std::vector<Point> line_of(const Point& a, const Point& b) {
    std::vector<Point> px;
    for_each_line_pixel(a, b, [&](int x, int y) { px.push_back({x, y}); });
    return px;
}

}  // namespace

TEST(LineEdges, PixelsAreTheRoundedLineOnePerStepBetweenTheEnds) {
    EXPECT_EQ(line_of({0, 0}, {4, 2}), (std::vector<Point>{{1, 1}, {2, 1}, {3, 2}}));  // halves round up
    EXPECT_EQ(line_of({5, 5}, {5, 1}), (std::vector<Point>{{5, 4}, {5, 3}, {5, 2}}));
    EXPECT_TRUE(line_of({3, 3}, {4, 4}).empty());  // neighbours: no pixel between
    std::mt19937 rng(3);
    for (int trial = 0; trial < 2000; ++trial) {
        const Point a{int(rng() % 200), int(rng() % 200)}, b{int(rng() % 200), int(rng() % 200)};
        const std::vector<Point> px = line_of(a, b);
        const int dx = b[0] - a[0], dy = b[1] - a[1];
        const int n = std::max(std::abs(dx), std::abs(dy));
        ASSERT_EQ(int(px.size()), std::max(0, n - 1));
        const bool xmajor = std::abs(dx) >= std::abs(dy);
        for (size_t k = 0; k < px.size(); ++k) {
            const int64_t step = int64_t(k) + 1;
            const int major = xmajor ? px[k][0] - a[0] : px[k][1] - a[1];
            const int minor = xmajor ? px[k][1] - a[1] : px[k][0] - a[0];
            ASSERT_EQ(std::abs(major), step);
            // |minor - step d_minor / n| <= 1/2, exactly, halves rounding up.
            const int64_t off = 2 * int64_t(minor) * n - 2 * step * (xmajor ? dy : dx);
            ASSERT_LE(off, n) << "trial " << trial;
            ASSERT_GT(off, -n) << "trial " << trial;
        }
    }
}

TEST(LineEdges, FlagsAndValuesSurviveThePayloadExactly) {
    const int w = 80, h = 60;
    TriMesh dt = random_mesh(w, h, 120, 5);
    const std::vector<Edge> edges = interior_edges(dt);
    std::mt19937 rng(11);
    Payload p;
    p.grid_w = w;
    p.grid_h = h;
    p.vertices = dt.vertices;
    p.boundary_vertices = uint32_t(dt.boundary_vertex_count());
    p.step_index = {128, 140};
    p.values.assign(2, std::vector<int32_t>(dt.vertices.size()));
    for (auto& ch : p.values)
        for (auto& v : ch) v = int32_t(rng() % 2001) - 1000;
    p.line.assign(edges.size(), 0);
    size_t lines = 0;
    for (size_t i = 0; i < edges.size(); ++i)
        if (!line_of(dt.vertices[size_t(edges[i][0])], dt.vertices[size_t(edges[i][1])]).empty() && rng() % 3 == 0) {
            p.line[i] = 1;
            ++lines;
        }
    ASSERT_GT(lines, 20u);
    p.line_values.assign(2, {});
    for (auto& ch : p.line_values)
        for (size_t k = 0; k < lines; ++k) ch.push_back(int32_t(rng() % 4001) - 2000);
    std::vector<uint8_t> bytes;
    TriMesh work = dt;
    ASSERT_TRUE(write_payload(p, kVersion, work, bytes));
    Payload q;
    TriMesh mesh;
    Status s = read_payload(bytes.data(), bytes.size(), kVersion, w, h, 2, q, mesh);
    ASSERT_TRUE(s) << s.message;
    EXPECT_EQ(q.line, p.line);
    EXPECT_EQ(q.line_values, p.line_values);
    EXPECT_EQ(q.values, p.values);

    // Rendered: every line pixel shows its line's value (the last line
    // through it), every other pixel the spline.
    std::vector<float> with = render_payload(mesh, q), without;
    Payload plain = q;
    plain.line.clear();
    plain.line_values.clear();
    without = render_payload(mesh, plain);
    std::vector<int> owner(size_t(w) * h, -1);
    size_t k = 0;
    for (size_t i = 0; i < edges.size(); ++i)
        if (q.line[i]) {
            for (const Point& px : line_of(mesh.vertices[size_t(edges[i][0])], mesh.vertices[size_t(edges[i][1])]))
                owner[size_t(px[1]) * w + size_t(px[0])] = int(k);
            ++k;
        }
    const size_t gn = size_t(w) * h;
    for (size_t c = 0; c < 2; ++c)
        for (size_t i = 0; i < gn; ++i) {
            const float want = owner[i] < 0 ? without[c * gn + i]
                                            : float(double(q.line_values[c][size_t(owner[i])]) *
                                                    step_from_index(q.step_index[c]));
            ASSERT_EQ(with[c * gn + i], want) << "channel " << c << " pixel " << i;
        }

    // Version 4 cannot carry lines; an edge without pixels cannot be one.
    std::vector<uint8_t> v4;
    work = dt;
    EXPECT_FALSE(write_payload(p, 4, work, v4));
    for (size_t i = 0; i < edges.size(); ++i)
        if (line_of(dt.vertices[size_t(edges[i][0])], dt.vertices[size_t(edges[i][1])]).empty()) {
            Payload bad = p;
            bad.line[i] = 1;
            std::vector<uint8_t> out;
            work = dt;
            EXPECT_FALSE(write_payload(bad, kVersion, work, out));
            break;
        }
}

namespace {
// A grey field crossed by a one-pixel dark line drawn by the line rule, the
// segment's end pixels included.
Image line_image(int w, int h, Point a, Point b) {
    Image img = gtri_test::make_image(w, h, 1, [](int, int, int) { return 0.8f; });
    for_each_line_pixel(a, b, [&](int x, int y) { img.plane(0)[size_t(y) * size_t(w) + size_t(x)] = 0.1f; });
    img.plane(0)[size_t(a[1]) * size_t(w) + size_t(a[0])] = 0.1f;
    img.plane(0)[size_t(b[1]) * size_t(w) + size_t(b[0])] = 0.1f;
    return img;
}

struct Coded {
    std::vector<uint8_t> file;
    EncodeStats stats;
};

Coded encode_with(const Image& img, int vertices, bool lines) {
    EncodeInput in;
    in.image = &img;
    EncodeParams p;
    p.mesh = MeshMode::Adaptive;
    p.vertices = vertices;
    p.quality = 90;
    p.lines = lines;
    Coded c;
    Status s = encode(in, p, c.file, &c.stats);
    EXPECT_TRUE(s) << s.message;
    return c;
}
}  // namespace

TEST(LineEdges, AOnePixelLineIsCodedBetterWithThem) {
    // 60 vertices, the adaptive mesh. Measured: on 37.9 dB (69 lines), off
    // 34.3 dB (16 vertices: 25.1 / 24.7; 40: 30.0 / 28.1; 100: 32.9 / 30.1).
    // Not exact: the mesh is not drawn for lines, so its vertices are rarely
    // the line's own end points, and some lines paint the background where
    // the spline ramps beside the line.
    const Image img = line_image(96, 64, {10, 12}, {85, 50});
    const Coded on = encode_with(img, 60, true), off = encode_with(img, 60, false);
    Image out;
    FileInfo info;
    Mesh mesh;
    Status s = decode(on.file.data(), on.file.size(), out, info, &mesh);
    ASSERT_TRUE(s) << s.message;
    const double p_on = gtri_test::psnr(out, img);
    ASSERT_TRUE(decode(off.file.data(), off.file.size(), out, info));
    const double p_off = gtri_test::psnr(out, img);
    EXPECT_EQ(info.version, kWriteVersion);
    EXPECT_FALSE(mesh.line_edges.empty());
    EXPECT_EQ(mesh.line_edges, on.stats.mesh.line_edges);  // the decoder sees the encoder's lines
    EXPECT_TRUE(off.stats.mesh.line_edges.empty());
    EXPECT_GT(p_on, 37.0);
    EXPECT_GT(p_on, p_off + 2.5) << "on " << p_on << " off " << p_off;
}

TEST(LineEdges, UnderARateAutoGivesItsWinnerLines) {
    // `auto` searches its candidates without lines, then fills the budget
    // again with them on the winner alone: the file has lines, is better
    // than without them, keeps the budget, and is the same with one thread
    // or two (the winner's encoder is kept across threads). Thin dark lines
    // over a smooth field, more than the budget has vertices for.
    const int w = 128, h = 96;
    Image img = gtri_test::make_image(w, h, 1, [](int x, int y, int) { return float(0.6 + 0.002 * x + 0.001 * y); });
    for (const auto& [a, b] : std::vector<std::pair<Point, Point>>{
             {{5, 10}, {120, 30}}, {{8, 80}, {110, 20}}, {{20, 90}, {125, 70}}, {{60, 2}, {70, 93}}, {{3, 50}, {124, 55}}})
        for_each_line_pixel(a, b, [&](int x, int y) { img.plane(0)[size_t(y) * size_t(w) + size_t(x)] = 0.1f; });
    EncodeInput in;
    in.image = &img;
    std::vector<uint8_t> files[3];
    EncodeStats stats[3];
    for (int k = 0; k < 3; ++k) {
        EncodeParams p;
        p.target_bpp = 0.1;
        p.threads = k == 1 ? 2 : 1;
        p.lines = k != 2;
        Status s = encode(in, p, files[k], &stats[k]);
        ASSERT_TRUE(s) << s.message;
        EXPECT_LE(files[k].size(), size_t(0.1 * w * h / 8));
    }
    EXPECT_EQ(files[0], files[1]);
    EXPECT_FALSE(stats[0].mesh.line_edges.empty());
    EXPECT_TRUE(stats[2].mesh.line_edges.empty());
    EXPECT_GT(stats[0].psnr, stats[2].psnr);
    Image out;
    FileInfo info;
    Mesh mesh;
    ASSERT_TRUE(decode(files[0].data(), files[0].size(), out, info, &mesh));
    EXPECT_EQ(mesh.line_edges, stats[0].mesh.line_edges);
    EXPECT_NEAR(gtri_test::psnr(out, img), stats[0].psnr, 0.1);
}
