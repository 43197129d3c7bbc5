// Sharp edges (format version 2): wedges, rendering, coding, and what they buy.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "format/container.h"
#include "format/metadata.h"
#include "common/delaunay.h"
#include "format/payload.h"
#include "format/position_coder.h"
#include "common/raster.h"
#include "test_util.h"
#include "format/wedges.h"

using namespace gtri;

namespace {

TriMesh random_mesh(int w, int h, int n, unsigned seed) {
    TriMesh m = gtri_test::random_delaunay_mesh(w, h, n, seed);
    EXPECT_FALSE(m.tris.empty());
    return m;
}

struct Coded {
    std::vector<uint8_t> file;
    EncodeStats stats;
};

Coded encode_with(const Image& img, int vertices, bool edges, MeshMode mode = MeshMode::Geodesic) {
    EncodeInput in;
    in.image = &img;
    EncodeParams p;
    p.mesh = mode;
    p.vertices = vertices;
    p.quality = 90;
    p.edges = edges;
    Coded c;
    Status s = encode(in, p, c.file, &c.stats);
    EXPECT_TRUE(s) << s.message;
    return c;
}

double decoded_psnr(const Coded& c, const Image& img, Mesh* mesh = nullptr, FileInfo* info_out = nullptr) {
    Image out;
    FileInfo info;
    Status s = decode(c.file.data(), c.file.size(), out, info, mesh);
    EXPECT_TRUE(s) << s.message;
    if (info_out) *info_out = info;
    return gtri_test::psnr(out, img);
}

}  // namespace

TEST(SharpEdges, WedgesSplitFansOnlyWhereTwoSharpEdgesMeet) {
    TriMesh m = random_mesh(64, 48, 60, 3);
    const std::vector<Edge> edges = interior_edges(m);
    std::vector<uint8_t> none(edges.size(), 0);
    EXPECT_EQ(build_wedges(m, none).unknowns, int(m.vertices.size()));
    // One sharp edge between two interior vertices splits nothing.
    size_t lone = edges.size();
    std::vector<uint8_t> border(m.vertices.size(), 0);
    for (size_t t = 0; t < m.tris.size(); ++t)
        for (int i = 0; i < 3; ++i)
            if (m.nbr[t][size_t(i)] < 0) border[size_t(m.tris[t][(i + 1) % 3])] = border[size_t(m.tris[t][(i + 2) % 3])] = 1;
    for (size_t e = 0; e < edges.size() && lone == edges.size(); ++e)
        if (!border[size_t(edges[e][0])] && !border[size_t(edges[e][1])]) lone = e;
    ASSERT_LT(lone, edges.size());
    std::vector<uint8_t> one = none;
    one[lone] = 1;
    EXPECT_EQ(build_wedges(m, one).unknowns, int(m.vertices.size()));
    // Every edge sharp: every triangle corner is a wedge of its own.
    std::vector<uint8_t> all(edges.size(), 1);
    EXPECT_EQ(build_wedges(m, all).unknowns, int(3 * m.tris.size()));
}

// The coefficient coders predict from the graph's earlier neighbours: the
// decoder's own graph of them must hold exactly those, each once.
TEST(SharpEdges, EarlierNeighbourGraphIsTheGraphsSmallerNeighbours) {
    TriMesh m = random_mesh(64, 48, 80, 5);
    const std::vector<Edge> edges = interior_edges(m);
    std::mt19937 rng(7);
    std::vector<uint8_t> some(edges.size(), 0);
    for (auto& s : some) s = rng() % 4 == 0;
    for (const auto& sharp : {std::vector<uint8_t>(), some, std::vector<uint8_t>(edges.size(), 1)}) {
        const Wedges w = build_wedges(m, sharp);
        const VertexGraph full = unknown_graph(w), earlier = earlier_neighbour_graph(w);
        ASSERT_EQ(full.start.size(), size_t(w.unknowns) + 1);
        ASSERT_EQ(earlier.start.size(), full.start.size());
        // The full graph from its definition: corners of one triangle.
        std::vector<std::set<int32_t>> expect(size_t(w.unknowns));
        for (const auto& c : w.corner)
            for (int i = 0; i < 3; ++i)
                for (int k = 1; k <= 2; ++k) expect[size_t(c[size_t(i)])].insert(c[size_t((i + k) % 3)]);
        size_t links = 0;
        for (size_t v = 0; v < expect.size(); ++v) {
            const std::vector<int32_t> got(full.list.begin() + full.start[v], full.list.begin() + full.start[v + 1]);
            EXPECT_EQ(got, std::vector<int32_t>(expect[v].begin(), expect[v].end())) << "unknown " << v;
            std::vector<int32_t> e(earlier.list.begin() + earlier.start[v], earlier.list.begin() + earlier.start[v + 1]);
            std::sort(e.begin(), e.end());
            std::vector<int32_t> smaller;
            for (int32_t u : expect[v])
                if (size_t(u) < v) smaller.push_back(u);
            EXPECT_EQ(e, smaller) << "unknown " << v;
            links += smaller.size();
        }
        EXPECT_GE(links, size_t(w.unknowns));  // not empty: about 3 links an unknown unsplit, 1 split into corners
    }
}

TEST(SharpEdges, RenderingIsWatertightAndJumpsExactlyAlongEdges) {
    // With every edge sharp each triangle carries its own values; give every
    // corner of triangle t the value t. Each pixel must then show the index of
    // the one triangle that owns it: nothing left unpainted, nothing painted
    // by a neighbour across an edge.
    const int w = 57, h = 41;
    TriMesh m = random_mesh(w, h, 80, 11);
    const std::vector<Edge> edges = interior_edges(m);
    Wedges wg = build_wedges(m, std::vector<uint8_t>(edges.size(), 1));
    std::vector<float> values(size_t(wg.unknowns), -1.0f);
    for (size_t t = 0; t < m.tris.size(); ++t)
        for (int k = 0; k < 3; ++k) values[size_t(wg.corner[t][size_t(k)])] = float(t);
    std::vector<float> plane(size_t(w) * h, -7.0f);
    render_plane(m, wg.corner, values.data(), w, h, plane.data());
    std::vector<uint8_t> hits;
    std::vector<int32_t> owner = pixel_owners(m, w, h, &hits);
    std::vector<char> is_vertex(plane.size(), 0);
    for (const Point& v : m.vertices) is_vertex[size_t(v[1]) * w + size_t(v[0])] = 1;
    for (size_t p = 0; p < plane.size(); ++p) {
        ASSERT_NE(plane[p], -7.0f) << "pixel " << p << " unpainted";
        if (is_vertex[p]) continue;
        ASSERT_EQ(hits[p], 1) << "pixel " << p;
        ASSERT_FLOAT_EQ(plane[p], float(owner[p])) << "pixel " << p << " painted from the wrong side";
    }
}

TEST(SharpEdges, FlagsAndWedgeValuesSurviveThePayloadExactly) {
    const int w = 80, h = 60;
    TriMesh dt = random_mesh(w, h, 120, 5);
    const std::vector<Edge> edges = interior_edges(dt);
    std::mt19937 rng(9);
    Payload p;
    p.grid_w = w;
    p.grid_h = h;
    p.vertices = dt.vertices;
    p.boundary_vertices = uint32_t(dt.boundary_vertex_count());
    p.sharp.resize(edges.size());
    for (auto& s : p.sharp) s = uint8_t(rng() % 4 == 0);
    const Wedges wg = build_wedges(dt, p.sharp);
    ASSERT_GT(wg.unknowns, int(dt.vertices.size()));
    p.step_index = {128, 140};
    p.values.assign(2, std::vector<int32_t>(size_t(wg.unknowns)));
    for (auto& ch : p.values)
        for (auto& v : ch) v = int32_t(rng() % 2001) - 1000;
    std::vector<uint8_t> bytes;
    TriMesh work = dt;
    ASSERT_TRUE(write_payload(p, 2, work, bytes));
    Payload q;
    TriMesh mesh;
    Status s = read_payload(bytes.data(), bytes.size(), 2, w, h, 2, q, mesh);
    ASSERT_TRUE(s) << s.message;
    EXPECT_EQ(q.sharp, p.sharp);
    EXPECT_EQ(q.values, p.values);
    // Version 1 cannot carry sharp edges.
    std::vector<uint8_t> v1;
    work = dt;
    EXPECT_FALSE(write_payload(p, 1, work, v1));
}

// Wedge numbering (which unknown sits at which corner) and rendering depend
// on the mesh, not on how its triangles are stored: the same flags and values
// on a reordered copy give the same picture, bit for bit, once the corners
// are rotated as read_payload rotates them (without it, pixels differ in the
// last bit: the barycentric sums follow the corner order).
TEST(SharpEdges, WedgesAndRenderingIgnoreTriangleStorageOrder) {
    const int w = 70, h = 50;
    TriMesh m = random_mesh(w, h, 110, 21);
    m.rotate_to_smallest_vertex();
    const std::vector<Edge> edges = interior_edges(m);
    std::mt19937 rng(4);
    std::vector<uint8_t> sharp(edges.size());
    for (auto& s : sharp) s = uint8_t(rng() % 3 == 0);
    const Wedges ref = build_wedges(m, sharp);
    ASSERT_GT(ref.unknowns, int(m.vertices.size()));
    std::vector<float> values(size_t(ref.unknowns));
    for (auto& v : values) v = float(rng() % 1000) / 999.0f;
    // Unknown at corner (triangle, vertex), triangles by their sorted triple.
    auto corners = [](const TriMesh& t, const Wedges& wg) {
        std::vector<std::pair<std::array<int32_t, 4>, int32_t>> keyed;  // (sorted triple, vertex) -> unknown
        for (size_t i = 0; i < t.tris.size(); ++i) {
            std::array<int32_t, 3> s = t.tris[i];
            std::sort(s.begin(), s.end());
            for (int k = 0; k < 3; ++k)
                keyed.push_back({{s[0], s[1], s[2], t.tris[i][size_t(k)]}, wg.corner[i][size_t(k)]});
        }
        std::sort(keyed.begin(), keyed.end());
        return keyed;
    };
    std::vector<float> want(size_t(w) * h);
    render_plane(m, ref.corner, values.data(), w, h, want.data());
    for (int trial = 0; trial < 4; ++trial) {
        TriMesh s = gtri_test::storage_shuffled(m, rng);
        ASSERT_NE(s.tris, m.tris);
        s.rotate_to_smallest_vertex();
        EXPECT_EQ(s.canonical_triangles(), m.canonical_triangles());
        TriMesh rebuilt = s;
        ASSERT_TRUE(rebuilt.build_adjacency());
        EXPECT_EQ(rebuilt.nbr, s.nbr);  // the rotation kept each nbr row with its triangle
        EXPECT_EQ(interior_edges(s), edges);
        const Wedges wg = build_wedges(s, sharp);
        EXPECT_EQ(wg.unknowns, ref.unknowns);
        EXPECT_EQ(wg.vertex_of, ref.vertex_of);
        EXPECT_EQ(corners(s, wg), corners(m, ref)) << "trial " << trial;
        std::vector<float> got(size_t(w) * h, -1.0f);
        render_plane(s, wg.corner, values.data(), w, h, got.data());
        EXPECT_EQ(got, want) << "trial " << trial;
    }
}

TEST(SharpEdges, TwoRegionsSplitByAnObliqueLineAreCodedNearlyExactly) {
    // 0.2 | 0.8 across y = 0.45 x + 20 on 160 x 120, 40 vertices, the
    // geodesic mesh. Measured (8-bit-free PSNR, peak 1): on 30.8 dB, off
    // 27.4 dB (20 vertices: 28.1 / 19.5; 100: 34.4 / 29.4). Not yet "exact":
    // vertices sit on pixel centres beside the step, so the sharp chain
    // zig-zags between the two rows of vertices along it.
    Image img = gtri_test::make_image(160, 120, 1, [](int x, int y, int) { return y < 0.45 * x + 20 ? 0.2f : 0.8f; });
    Coded on = encode_with(img, 40, true), off = encode_with(img, 40, false);
    Mesh mesh;
    FileInfo info;
    const double p_on = decoded_psnr(on, img, &mesh, &info), p_off = decoded_psnr(off, img);
    EXPECT_EQ(info.version, kWriteVersion);
    EXPECT_FALSE(mesh.sharp_edges.empty());
    EXPECT_EQ(mesh.sharp_edges, on.stats.mesh.sharp_edges);  // the decoder sees the encoder's sharp edges
    EXPECT_EQ(mesh.triangles, on.stats.mesh.triangles);
    EXPECT_GT(p_on, 30.0) << "edges on";
    EXPECT_GT(p_on, p_off + 3.0) << "on " << p_on << " off " << p_off;
}

TEST(SharpEdges, ADiscOnABackgroundIsCodedNearlyExactly) {
    // Radius 40 on 128 x 128, 60 vertices, geodesic mesh. Measured with the
    // geodesic default alpha 1.5: on 28.2 dB, off 25.6 dB (alpha 1.0: 28.3 /
    // 24.3; the stronger anisotropy helps the continuous spline more).
    Image img = gtri_test::make_image(128, 128, 1, [](int x, int y, int) {
        const double dx = x - 60.5, dy = y - 66.0;
        return dx * dx + dy * dy < 40.0 * 40.0 ? 0.85f : 0.15f;
    });
    Coded on = encode_with(img, 60, true), off = encode_with(img, 60, false);
    const double p_on = decoded_psnr(on, img), p_off = decoded_psnr(off, img);
    EXPECT_GT(p_on, 27.5);
    EXPECT_GT(p_on, p_off + 2.0) << "on " << p_on << " off " << p_off;
}

TEST(SharpEdges, EdgesOffWritesNoSharpEdge) {
    Image img = gtri_test::disc_image(64, 48);
    Coded off = encode_with(img, 80, false);
    FileInfo info;
    Mesh mesh;
    decoded_psnr(off, img, &mesh, &info);
    EXPECT_EQ(info.version, kWriteVersion);
    EXPECT_TRUE(mesh.sharp_edges.empty());
    EXPECT_FALSE(mesh.triangles.empty());
}

TEST(SharpEdges, VersionOneFilesStillDecode) {
    // Written by the version 1 encoder, kept as it was.
    FILE* f = std::fopen(GTRI_TESTIMAGES "/v1_phantom64.gtri", "rb");
    ASSERT_NE(f, nullptr);
    std::vector<uint8_t> file(1 << 16);
    file.resize(std::fread(file.data(), 1, file.size(), f));
    std::fclose(f);
    Image out;
    FileInfo info;
    Mesh mesh;
    Status s = decode(file.data(), file.size(), out, info, &mesh);
    ASSERT_TRUE(s) << s.message;
    EXPECT_EQ(info.version, 1);
    EXPECT_EQ(out.width, 64);
    EXPECT_TRUE(mesh.sharp_edges.empty());
    double lo = 1, hi = 0;
    for (float v : out.data) lo = std::min<double>(lo, v), hi = std::max<double>(hi, v);
    EXPECT_GT(hi - lo, 0.5);  // the phantom, not a flat field
}

namespace {
using gtri_test::expect_decodes_as_recorded;
using gtri_test::read_testimage;

}  // namespace

TEST(SharpEdges, VersionTwoFilesStillDecode) {
    // Written by the version 2 encoder (64 x 64 phantom, adaptive
    // mesh, sharp edges on, 1.5 bpp), with that decoder's 8-bit output.
    expect_decodes_as_recorded("v2_phantom64.gtri", "v2_phantom64_decoded.pgm", 2);
}

TEST(SharpEdges, VersionThreeFilesDecodeAsRecorded) {
    // Written by the first version 3 encoder (same settings as the
    // version 2 file): guards the version 3 models and their priors.
    expect_decodes_as_recorded("v3_phantom64.gtri", "v3_phantom64_decoded.pgm", 3);
}

TEST(SharpEdges, VersionFourFilesDecodeAsRecorded) {
    // Written by the first version 4 encoder (same settings as the
    // version 3 file): guards the version 4 flip rounds.
    expect_decodes_as_recorded("v4_phantom64.gtri", "v4_phantom64_decoded.pgm", 4);
}

TEST(SharpEdges, VersionFiveFilesDecodeAsRecorded) {
    // Written by the first version 5 encoder (a 64 x 64 grey crop
    // of pic5, adaptive mesh, 70 vertices; 30 sharp edges, 73 line edges):
    // guards the line edges' flags, values and painting.
    expect_decodes_as_recorded("v5_pic5crop64.gtri", "v5_pic5crop64_decoded.pgm", 5);
}

TEST(SharpEdges, VersionSixFilesDecodeAsRecorded) {
    // Written by the first version 6 encoder (the same crop of
    // pic5 at 0.5 bpp, adaptive mesh, 150 vertices, one sharp edge, step 8
    // levels with level 7 snapped to 6.53 steps): guards the snapped levels.
    expect_decodes_as_recorded("v6_pic5crop64.gtri", "v6_pic5crop64_decoded.pgm", 6);
    const std::vector<uint8_t> file = read_testimage("v6_pic5crop64.gtri");
    ASSERT_FALSE(file.empty());
    // Without its snap the same file decodes to other pixels.
    Image with, without;
    FileInfo info;
    ASSERT_TRUE(decode(file.data(), file.size(), with, info));
    Container c;
    ASSERT_TRUE(parse_container(file.data(), file.size(), c));
    Payload p;
    TriMesh mesh;
    ASSERT_TRUE(read_payload(c.payload, c.payload_size, 6, 64, 64, 1, p, mesh));
    ASSERT_EQ(p.snaps.size(), 1u);
    ASSERT_EQ(p.snaps[0].size(), 1u);
    EXPECT_EQ(p.snaps[0][0], (Snap{7, -121}));
    const std::vector<float> snapped = render_payload(mesh, p);
    p.snaps.clear();
    const std::vector<float> plain = render_payload(mesh, p);
    EXPECT_NE(snapped, plain);
    for (size_t i = 0; i < plain.size(); ++i) ASSERT_EQ(snapped[i], with.data[i]) << i;
}

TEST(SharpEdges, VersionSevenFilesDecodeAsRecorded) {
    // Written by the first version 7 encoder (a 64 x 64 grey
    // crop of pic5 at (240, 180), adaptive mesh, 150 vertices, gtri:lattice
    // 2): guards the lattice's coarse tree and the decoder's sort along the
    // clamped last column and row (63 is odd).
    expect_decodes_as_recorded("v7_pic5crop64.gtri", "v7_pic5crop64_decoded.pgm", 7);
    const std::vector<uint8_t> file = read_testimage("v7_pic5crop64.gtri");
    ASSERT_FALSE(file.empty());
    Container c;
    ASSERT_TRUE(parse_container(file.data(), file.size(), c));
    Payload p;
    TriMesh mesh;
    ASSERT_TRUE(read_payload(c.payload, c.payload_size, 7, 64, 64, 1, p, mesh));
    EXPECT_EQ(p.position_shift, 1);
    ASSERT_EQ(p.vertices.size(), 150u);
    size_t clamped = 0;
    for (const Point& v : p.vertices) {
        EXPECT_TRUE((v[0] % 2 == 0 || v[0] == 63) && (v[1] % 2 == 0 || v[1] == 63)) << v[0] << "," << v[1];
        clamped += v[0] == 63 || v[1] == 63;
    }
    EXPECT_GE(clamped, 3u);  // three corners at least
    std::vector<Point> sorted = p.vertices;
    sort_canonical(sorted);
    EXPECT_EQ(sorted, p.vertices);  // canonical order
}

TEST(SharpEdges, VersionEightFilesDecodeAsRecorded) {
    // Written by the first version 8 encoder through oiiotool (the v7 file's
    // crop and settings, with an Artist, XResolution, ResolutionUnit, a
    // matrix and oiiotool's own Software and Exif:ImageHistory): guards the
    // compact metadata chunk, whose items must come back exactly.
    expect_decodes_as_recorded("v8_pic5crop64.gtri", "v8_pic5crop64_decoded.pgm", 8);
    const std::vector<uint8_t> file = read_testimage("v8_pic5crop64.gtri");
    ASSERT_FALSE(file.empty());
    FileInfo info;
    ASSERT_TRUE(read_info(file.data(), file.size(), info));
    gtri_test::expect_golden_metadata(info.metadata);
    // The metadata chunk is the compact one: the same items take far more
    // bytes in the verbose form.
    std::vector<uint8_t> verbose, compact;
    write_metadata(info.metadata, 7, verbose);
    write_metadata(info.metadata, 8, compact);
    EXPECT_LT(compact.size() + 300, verbose.size());
}
