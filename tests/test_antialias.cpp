// Format version 9: anti-aliased sharp edges and sub-pixel vertices
// (format/antialias.h, format/subpixel_coder.h, enc/subpixel_placement.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common/delaunay.h"
#include "common/raster.h"
#include "format/antialias.h"
#include "format/container.h"
#include "format/payload.h"
#include "format/position_coder.h"
#include "format/wedges.h"
#include "test_util.h"

using namespace gtri;

namespace {
// An 8 x 4 grid with a vertical edge from (2, 0) to (2, 3): the image's
// corners and the edge's ends.
TriMesh column_mesh() {
    std::vector<Point> v = {{0, 0}, {7, 0}, {0, 3}, {7, 3}, {2, 0}, {2, 3}};
    sort_canonical(v);
    TriMesh m;
    EXPECT_TRUE(delaunay_triangulate(v, m));
    m.rotate_to_smallest_vertex();
    return m;
}

int vertex_at(const TriMesh& m, Point p) {
    return int(std::find(m.vertices.begin(), m.vertices.end(), p) - m.vertices.begin());
}

// The payload of column_mesh with the edge sharp, 0 on its left and 1 on its
// right (step 1/256: the integers 0 and 256), both its ends moved by
// `quarters` of a pixel along x.
Payload column_payload(const TriMesh& m, int quarters, bool antialias) {
    Payload p;
    p.grid_w = 8;
    p.grid_h = 4;
    p.vertices = m.vertices;
    p.boundary_vertices = uint32_t(m.boundary_vertex_count());
    p.step_index = {128};
    const std::vector<Edge> edges = interior_edges(m);
    const int a = vertex_at(m, {2, 0}), b = vertex_at(m, {2, 3});
    p.sharp.assign(edges.size(), 0);
    for (size_t i = 0; i < edges.size(); ++i)
        if (edges[i] == Edge{std::min(a, b), std::max(a, b)}) p.sharp[i] = 1;
    const Wedges w = build_wedges(m, p.sharp);
    p.values.assign(1, std::vector<int32_t>(size_t(w.unknowns), 0));
    for (size_t t = 0; t < m.tris.size(); ++t) {
        double cx = 0;
        for (int32_t v : m.tris[t]) cx += m.vertices[size_t(v)][0] / 3.0;
        for (int32_t u : w.corner[t]) p.values[0][size_t(u)] = cx > 2.0 ? 256 : 0;
    }
    p.antialias = antialias;
    if (quarters != 0) {
        p.offsets.assign(m.vertices.size(), Offset{0, 0});
        p.offsets[size_t(a)][0] = p.offsets[size_t(b)][0] = int8_t(quarters);
    }
    return p;
}
}  // namespace

TEST(AntiAlias, APixelASideCrossesTakesItsSubSamplesMean) {
    const TriMesh m = column_mesh();
    // A quarter pixel right of x = 2: the sub-samples of column 2 lie at
    // 1.625, 1.875, 2.125 (left) and 2.375 (right), so 1/4 of the right's
    // value; columns 1 and 3 do not meet the side and keep their own.
    const Payload p = column_payload(m, 1, true);
    std::vector<uint8_t> bytes;
    TriMesh work = m;
    ASSERT_TRUE(write_payload(p, kVersion, work, bytes));
    Payload q;
    TriMesh mesh;
    Status s = read_payload(bytes.data(), bytes.size(), kVersion, 8, 4, 1, q, mesh);
    ASSERT_TRUE(s) << s.message;
    EXPECT_TRUE(q.antialias);
    EXPECT_EQ(q.offsets, p.offsets);
    const std::vector<float> plane = render_payload(mesh, q);
    for (int y = 0; y < 4; ++y) {
        EXPECT_FLOAT_EQ(plane[size_t(y) * 8 + 1], 0.0f) << y;
        EXPECT_FLOAT_EQ(plane[size_t(y) * 8 + 2], 0.25f) << y;
        EXPECT_FLOAT_EQ(plane[size_t(y) * 8 + 3], 1.0f) << y;
    }
    // Half a pixel right: the side runs along the pixels' border, column 2
    // all left (the closed square meets the side: sub-sampled, all four
    // sub-samples left), column 3 all right.
    const std::vector<float> half = render_payload(m, column_payload(m, 2, true));
    for (int y = 0; y < 4; ++y) {
        EXPECT_FLOAT_EQ(half[size_t(y) * 8 + 2], 0.0f) << y;
        EXPECT_FLOAT_EQ(half[size_t(y) * 8 + 3], 1.0f) << y;
    }
    // On the pixel centres, anti-aliased: column 2 half and half.
    const std::vector<float> centred = render_payload(m, column_payload(m, 0, true));
    for (int y = 0; y < 4; ++y) EXPECT_FLOAT_EQ(centred[size_t(y) * 8 + 2], 0.5f) << y;
    // Without anti-aliasing the side's own pixels take one side's value.
    const std::vector<float> hard = render_payload(m, column_payload(m, 0, false));
    for (int y = 0; y < 4; ++y) EXPECT_TRUE(hard[size_t(y) * 8 + 2] == 0.0f || hard[size_t(y) * 8 + 2] == 1.0f);
}

TEST(AntiAlias, RowsAreTheSameWhateverTheMeshStorageOrder) {
    std::mt19937 rng(5);
    const TriMesh m = gtri_test::random_delaunay_mesh(40, 30, 60, 3);
    const std::vector<Edge> edges = interior_edges(m);
    std::vector<uint8_t> sharp(edges.size(), 0);
    for (auto& b : sharp) b = rng() % 4 == 0;
    const TriMesh fine = fine_mesh(m, {});
    const Wedges w = build_wedges(m, sharp);
    const std::vector<uint32_t> pixels = antialiased_pixels(fine, edges, sharp, 40, 30);
    ASSERT_GT(pixels.size(), 50u);
    const PixelRows a = antialias_rows(fine, w.corner, pixels, 40, 30);
    // Every row's weights sum to one (a mean of barycentric weights).
    for (size_t k = 0; k < pixels.size(); ++k) {
        double sum = 0;
        for (uint32_t j = a.start[k]; j < a.start[k + 1]; ++j) sum += a.weight[j];
        EXPECT_NEAR(sum, 1.0, 1e-12) << k;
    }
    TriMesh shuffled = gtri_test::storage_shuffled(m, rng);
    shuffled.rotate_to_smallest_vertex();
    const Wedges ws = build_wedges(shuffled, sharp);
    const PixelRows b = antialias_rows(fine_mesh(shuffled, {}), ws.corner, pixels, 40, 30);
    std::vector<float> values(size_t(w.unknowns));
    for (auto& v : values) v = float(rng() % 1000) / 1000.0f;
    std::vector<float> pa(40 * 30, 0.0f), pb(40 * 30, 0.0f);
    apply_rows(a, values.data(), pa.data());
    apply_rows(b, values.data(), pb.data());
    EXPECT_EQ(pa, pb);
}

TEST(AntiAlias, OffsetsAreCheckedOnBothSides) {
    const TriMesh m = column_mesh();
    std::vector<uint8_t> bytes;
    TriMesh work = m;
    // An offset on a vertex that ends no sharp edge is refused by the writer.
    Payload p = column_payload(m, 1, true);
    p.offsets[size_t(vertex_at(m, {7, 3}))] = {1, 0};
    EXPECT_FALSE(write_payload(p, kVersion, work, bytes));
    // Out of range, and across the border the vertex lies on.
    p = column_payload(m, 1, true);
    p.offsets[size_t(vertex_at(m, {2, 0}))] = {3, 0};
    EXPECT_FALSE(write_payload(p, kVersion, work, bytes));
    p = column_payload(m, 1, true);
    p.offsets[size_t(vertex_at(m, {2, 0}))] = {1, 1};
    EXPECT_FALSE(write_payload(p, kVersion, work, bytes));
    // Version 8 has neither.
    EXPECT_FALSE(write_payload(column_payload(m, 0, true), 8, work, bytes));
    // A triangle an offset folds: a sliver of height 1/sqrt(29) (area 1/2),
    // its tip moved half a pixel across its base (and not, the other way).
    TriMesh sliver;
    sliver.vertices = {{0, 0}, {3, 1}, {5, 2}};
    sliver.tris = {{0, 1, 2}};
    ASSERT_TRUE(sliver.build_adjacency());
    EXPECT_TRUE(fine_mesh_is_positive(fine_mesh(sliver, {})));
    EXPECT_TRUE(fine_mesh_is_positive(fine_mesh(sliver, {{0, 0}, {0, -2}, {0, 0}})));
    EXPECT_FALSE(fine_mesh_is_positive(fine_mesh(sliver, {{0, 0}, {0, 2}, {0, 0}})));
}

namespace {
// A rotated square and a disc, anti-aliased by 16 x 16 supersampling.
Image drawing(int w, int h) {
    return gtri_test::make_image(w, h, 1, [&](int x, int y, int) {
        int in_square = 0, in_disc = 0;
        for (int j = 0; j < 16; ++j)
            for (int i = 0; i < 16; ++i) {
                const double px = x - 0.5 + (i + 0.5) / 16.0, py = y - 0.5 + (j + 0.5) / 16.0;
                const double u = (px - 30.3) * 0.8 + (py - 29.1) * 0.6, v = -(px - 30.3) * 0.6 + (py - 29.1) * 0.8;
                in_square += std::fabs(u) < 16.2 && std::fabs(v) < 11.7;
                in_disc += (px - 70.2) * (px - 70.2) + (py - 40.6) * (py - 40.6) < 14.3 * 14.3;
            }
        return float(0.15 + 0.6 * in_square / 256.0 + 0.3 * in_disc / 256.0);
    });
}
}  // namespace

TEST(AntiAlias, TheEncoderDrawsAnAntiAliasedDrawingAntiAliased) {
    const Image img = drawing(96, 64);
    EncodeInput in;
    in.image = &img;
    // (The geodesic mesh: it always runs with sharp edges. The adaptive mesh
    // draws this drawing's ramps without any at this rate.)
    EncodeParams params;
    params.mesh = MeshMode::Geodesic;
    params.target_bpp = 0.3;
    std::vector<uint8_t> file;
    Status s = encode(in, params, file);
    ASSERT_TRUE(s) << s.message;
    Container c;
    ASSERT_TRUE(parse_container(file.data(), file.size(), c));
    EXPECT_EQ(c.header.version, kWriteVersion);
    Payload p;
    TriMesh mesh;
    ASSERT_TRUE(read_payload(c.payload, c.payload_size, c.header.version, 96, 64, 1, p, mesh));
    ASSERT_TRUE(p.antialias);
    // The same values drawn without anti-aliasing fit the drawing worse.
    Image aa, hard;
    aa.resize(96, 64, 1);
    hard.resize(96, 64, 1);
    render_payload(mesh, p, nullptr, 1, aa.data.data());
    Payload plain = p;
    plain.antialias = false;
    plain.offsets.clear();
    render_payload(mesh, plain, nullptr, 1, hard.data.data());
    const double p_aa = gtri_test::psnr(aa, img), p_hard = gtri_test::psnr(hard, img);
    // (Measured: 30.2 against 29.6 dB.)
    EXPECT_GT(p_aa, p_hard + 0.3) << "anti-aliased " << p_aa << " hard " << p_hard;
    // And the decoder gives what the encoder measured.
    Image out;
    FileInfo info;
    ASSERT_TRUE(decode(file.data(), file.size(), out, info));
    EXPECT_NEAR(gtri_test::psnr(out, img), p_aa, 1e-6);
}

TEST(AntiAlias, VersionNineFilesDecodeAsRecorded) {
    // Written by the first version 9 encoder through oiiotool (a 64 x 64
    // anti-aliased drawing, gtri:mesh geodesic, 0.5 bpp): guards the
    // anti-aliased drawing and the offsets' code.
    gtri_test::expect_decodes_as_recorded("v9_drawing64.gtri", "v9_drawing64_decoded.pgm", 9);
    const std::vector<uint8_t> file = gtri_test::read_testimage("v9_drawing64.gtri");
    ASSERT_FALSE(file.empty());
    Container c;
    ASSERT_TRUE(parse_container(file.data(), file.size(), c));
    Payload p;
    TriMesh mesh;
    ASSERT_TRUE(read_payload(c.payload, c.payload_size, c.header.version, 64, 64, 1, p, mesh));
    EXPECT_TRUE(p.antialias);
    EXPECT_FALSE(p.offsets.empty());
}

TEST(AntiAlias, CentreRowsAreAntialiasRowsCentres) {
    // centre_rows (one sample a pixel) gives the same rows as the centres
    // antialias_rows computes beside its sub-samples, vertex pixels too.
    std::mt19937 rng(11);
    const TriMesh m = gtri_test::random_delaunay_mesh(40, 30, 60, 4);
    const TriMesh fine = fine_mesh(m, {});
    const Wedges w = build_wedges(m, std::vector<uint8_t>(interior_edges(m).size(), 0));
    std::vector<uint32_t> pixels;
    for (uint32_t p = 0; p < 40 * 30; ++p)
        if (rng() % 3 == 0) pixels.push_back(p);
    for (const Point& v : m.vertices) pixels.push_back(uint32_t(v[1] * 40 + v[0]));
    std::sort(pixels.begin(), pixels.end());
    pixels.erase(std::unique(pixels.begin(), pixels.end()), pixels.end());
    PixelRows centres;
    antialias_rows(fine, w.corner, pixels, 40, 30, &centres);
    const PixelRows alone = centre_rows(fine, w.corner, pixels, 40, 30);
    EXPECT_EQ(alone.pixel, centres.pixel);
    EXPECT_EQ(alone.start, centres.start);
    EXPECT_EQ(alone.unknown, centres.unknown);
    EXPECT_EQ(alone.weight, centres.weight);
    // And they are the spline as rendered at those centres.
    std::vector<float> values(size_t(w.unknowns));
    for (auto& v : values) v = float(rng() % 1000) / 1000.0f;
    std::vector<float> rendered(40 * 30, 0.0f), rows(40 * 30, 0.0f);
    render_plane(m, w.corner, values.data(), 40, 30, rendered.data());
    apply_rows(alone, values.data(), rows.data());
    for (uint32_t p : pixels) EXPECT_NEAR(rows[p], rendered[p], 1e-6) << p;
}
