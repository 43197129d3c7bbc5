#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "common/delaunay.h"
#include "format/flip_coder.h"
#include "format/position_coder.h"
#include "test_util.h"

using namespace gtri;

// The canonical triangles of `pts` triangulated in a shuffled order: the
// same indices, a different insertion order; the result re-indexed back to
// `pts`' numbering and its canonical flips re-run (ties are broken by
// index, so numbering matters). Empty if the triangulation fails.
static std::vector<std::array<int32_t, 3>> shuffled_triangles(const std::vector<Point>& pts, std::mt19937& rng) {
    std::vector<int> perm(pts.size());
    for (size_t i = 0; i < perm.size(); ++i) perm[i] = int(i);
    std::shuffle(perm.begin(), perm.end(), rng);
    std::vector<Point> shuffled(pts.size());
    for (size_t i = 0; i < perm.size(); ++i) shuffled[i] = pts[size_t(perm[i])];
    TriMesh m;
    if (!delaunay_triangulate(shuffled, m)) return {};
    TriMesh back;
    back.vertices = pts;
    for (auto t : m.tris) back.tris.push_back({perm[size_t(t[0])], perm[size_t(t[1])], perm[size_t(t[2])]});
    if (!back.build_adjacency()) return {};
    lawson_to_delaunay(back);
    return back.canonical_triangles();
}

// The canonical Delaunay triangulation must not depend on the order in which
// CGAL sees the points; lattices are full of cocircular quadruples.
TEST(Delaunay, CocircularLatticeIsOrderIndependent) {
    std::vector<Point> pts;
    for (int y = 0; y < 9; ++y)
        for (int x = 0; x < 11; ++x) pts.push_back({x * 3, y * 3});
    sort_canonical(pts);
    TriMesh ref;
    ASSERT_TRUE(delaunay_triangulate(pts, ref));
    ASSERT_TRUE(ref.is_valid_rectangle_triangulation(31, 25));
    auto ref_tris = ref.canonical_triangles();
    std::mt19937 rng(5);
    for (int trial = 0; trial < 10; ++trial) EXPECT_EQ(shuffled_triangles(pts, rng), ref_tris) << "trial " << trial;
}

TEST(Delaunay, LawsonFromAnyTriangulationReachesTheSameMesh) {
    std::mt19937 rng(9);
    std::vector<Point> pts = {{0, 0}, {60, 0}, {0, 40}, {60, 40}};
    for (int i = 0; i < 150; ++i) pts.push_back({int(rng() % 61), int(rng() % 41)});
    for (int x = 0; x <= 60; x += 10) pts.push_back({x, 20});  // collinear run
    sort_canonical(pts);
    TriMesh dt;
    ASSERT_TRUE(delaunay_triangulate(pts, dt));
    // Scramble it with random legal flips, then flip back with Lawson.
    TriMesh m = dt;
    int done = 0;
    for (int k = 0; k < 3000 && done < 400; ++k) {
        int t = int(rng() % m.tris.size()), i = int(rng() % 3);
        if (m.can_flip(t, i)) {
            m.flip(t, i);
            ++done;
        }
    }
    ASSERT_TRUE(m.is_valid_rectangle_triangulation(61, 41));
    EXPECT_NE(m.canonical_triangles(), dt.canonical_triangles());
    std::vector<std::array<int32_t, 2>> flips;
    size_t k = lawson_to_delaunay(m, &flips);
    EXPECT_EQ(k, flips.size());
    EXPECT_EQ(m.canonical_triangles(), dt.canonical_triangles());
}

TEST(Mesh, FlipKeepsAdjacencyConsistent) {
    std::mt19937 rng(2);
    std::vector<Point> pts = {{0, 0}, {30, 0}, {0, 30}, {30, 30}};
    for (int i = 0; i < 60; ++i) pts.push_back({int(rng() % 31), int(rng() % 31)});
    sort_canonical(pts);
    TriMesh m;
    ASSERT_TRUE(delaunay_triangulate(pts, m));
    for (int k = 0; k < 500; ++k) {
        int t = int(rng() % m.tris.size()), i = int(rng() % 3);
        if (m.can_flip(t, i)) m.flip(t, i);
    }
    TriMesh rebuilt = m;
    ASSERT_TRUE(rebuilt.build_adjacency());
    EXPECT_EQ(rebuilt.nbr, m.nbr);
    for (size_t v = 0; v < m.vertices.size(); ++v) {
        std::vector<int32_t> nb;
        m.neighbors(int(v), nb);
        EXPECT_GE(nb.size(), 2u);
        for (int32_t u : nb) {
            int t, i;
            EXPECT_TRUE(m.find_edge(int(v), u, t, i));
        }
    }
}

// The flip that carries a tag per half-edge: each tag must stay with its
// edge, on both of the edge's halves, through any flips, and the new
// diagonal's halves get the value given (the flip coder counts the edges a
// round created by these tags).
TEST(Mesh, TaggedFlipKeepsEachTagWithItsEdge) {
    std::mt19937 rng(4);
    std::vector<Point> pts = {{0, 0}, {40, 0}, {0, 30}, {40, 30}};
    for (int i = 0; i < 80; ++i) pts.push_back({int(rng() % 41), int(rng() % 31)});
    sort_canonical(pts);
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
    TriMesh m;
    ASSERT_TRUE(delaunay_triangulate(pts, m));
    auto tag_of = [](int32_t p, int32_t q) { return uint8_t(1 + (std::min(p, q) * 7 + std::max(p, q)) % 251); };
    auto edge_tag = [&](size_t t, int k) {
        return tag_of(m.tris[t][size_t((k + 1) % 3)], m.tris[t][size_t((k + 2) % 3)]);
    };
    std::vector<std::array<uint8_t, 3>> tag(m.tris.size());
    for (size_t t = 0; t < m.tris.size(); ++t)
        for (int k = 0; k < 3; ++k) tag[t][size_t(k)] = edge_tag(t, k);
    size_t flips = 0;
    for (int n = 0; n < 800; ++n) {
        const int t = int(rng() % m.tris.size()), i = int(rng() % 3);
        TriMesh::Quad q;
        if (!m.quad(t, i, q) || !m.is_strictly_convex(q)) continue;
        ASSERT_TRUE(m.can_flip(t, i));
        m.flip(t, i, tag, tag_of(q.a, q.d));
        ++flips;
    }
    ASSERT_GT(flips, 100u);
    for (size_t t = 0; t < m.tris.size(); ++t)
        for (int k = 0; k < 3; ++k) EXPECT_EQ(tag[t][size_t(k)], edge_tag(t, k)) << "triangle " << t << " corner " << k;
    TriMesh rebuilt = m;
    ASSERT_TRUE(rebuilt.build_adjacency());
    EXPECT_EQ(rebuilt.nbr, m.nbr);  // the tagged flip is the plain flip
}

// A scrambled mesh of random points with a collinear run on the border.
static TriMesh scrambled_mesh(unsigned seed, int flips) {
    std::mt19937 rng(seed);
    std::vector<Point> pts = {{0, 0}, {50, 0}, {0, 40}, {50, 40}};
    for (int i = 0; i < 120; ++i) pts.push_back({int(rng() % 51), int(rng() % 41)});
    for (int x = 5; x < 50; x += 5) pts.push_back({x, 0});
    sort_canonical(pts);
    TriMesh m;
    if (!delaunay_triangulate(pts, m)) return m;
    for (int k = 0, done = 0; k < 20 * flips && done < flips; ++k) {
        int t = int(rng() % m.tris.size()), i = int(rng() % 3);
        if (m.can_flip(t, i)) { m.flip(t, i); ++done; }
    }
    return m;
}

TEST(Mesh, ListedInteriorEdgesAreTheSortedInteriorEdges) {
    const TriMesh m = scrambled_mesh(3, 200);
    ASSERT_TRUE(m.is_valid_rectangle_triangulation(51, 41));
    std::vector<std::pair<int32_t, int32_t>> want;
    for (size_t t = 0; t < m.tris.size(); ++t)
        for (int i = 0; i < 3; ++i)
            if (m.nbr[t][size_t(i)] >= 0)
                want.push_back(std::minmax(m.tris[t][size_t((i + 1) % 3)], m.tris[t][size_t((i + 2) % 3)]));
    std::sort(want.begin(), want.end());
    want.erase(std::unique(want.begin(), want.end()), want.end());
    std::vector<TriMesh::ListedEdge> listed;
    m.list_interior_edges(listed);
    ASSERT_EQ(listed.size(), want.size());
    for (size_t k = 0; k < listed.size(); ++k) {
        EXPECT_EQ(std::make_pair(listed[k].a, listed[k].b), want[k]) << k;
        const auto& T = m.tris[size_t(listed[k].he / 3)];
        const int i = listed[k].he % 3;
        const std::pair<int32_t, int32_t> here = std::minmax(T[size_t((i + 1) % 3)], T[size_t((i + 2) % 3)]);
        EXPECT_EQ(here, want[k]) << "half-edge of " << k;
    }
}

// The flip coders rely on find_listed_edge answering exactly as find_edge
// (the same one of the edge's two triangles), also after flips moved edges.
TEST(Mesh, FindListedEdgeAnswersAsFindEdge) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
        TriMesh m = scrambled_mesh(seed, 100);
        std::vector<TriMesh::ListedEdge> listed;
        m.list_interior_edges(listed);
        const std::vector<uint8_t> border = m.border_vertices();
        std::mt19937 rng(seed + 100);
        size_t moved = 0, compared = 0;
        for (int round = 0; round < 4; ++round) {
            for (const auto& e : listed) {
                int t1 = -1, i1 = -1, t2 = -1, i2 = -1;
                const bool f1 = m.find_edge(e.a, e.b, t1, i1);
                const bool f2 = m.find_listed_edge(e, border, t2, i2);
                ASSERT_EQ(f1, f2) << e.a << "-" << e.b;
                if (!f1) { ++moved; continue; }
                ++compared;
                EXPECT_EQ(t1, t2) << e.a << "-" << e.b;
                EXPECT_EQ(i1, i2) << e.a << "-" << e.b;
            }
            for (int k = 0; k < 30; ++k) {  // move some edges away, and vtri with them
                int t = int(rng() % m.tris.size()), i = int(rng() % 3);
                if (m.can_flip(t, i)) m.flip(t, i);
            }
        }
        EXPECT_GT(moved, 0u);
        EXPECT_GT(compared, 500u);
    }
}

TEST(Mesh, BuildAdjacencyRejectsAnEdgeTwiceInOneDirection) {
    TriMesh m;
    m.vertices = {{0, 0}, {4, 0}, {0, 4}, {4, 4}};
    m.tris = {{0, 1, 2}, {0, 1, 3}};  // (0 -> 1) twice
    EXPECT_FALSE(m.build_adjacency());
    m.tris = {{0, 1, 3}, {0, 3, 2}};
    ASSERT_TRUE(m.build_adjacency());
    EXPECT_EQ(m.nbr[0][1], 1);  // across (3, 0)
    EXPECT_EQ(m.nbr[1][2], 0);  // across (0, 3)
    m.tris = {{0, 1, 7}};       // a vertex that does not exist
    EXPECT_FALSE(m.build_adjacency());
}

// Version 4's flip rounds visit, after the first, only the edges of the
// triangles the previous round's flips made. The plan must still reach the
// mesh the full rounds (versions 1-3) reach, with as many flips and fewer
// flags, and the decoder must rebuild the very mesh from them. (Random
// flips make targets that single flips onto target edges cannot always
// reach; with the flips through other diagonals both reach every one.)
TEST(FlipRounds, ChangedEdgeRoundsReachTheSameMeshWithFewerFlags) {
    size_t flags_full = 0, flags_changed = 0;
    int reached = 0;
    for (unsigned seed = 1; seed <= 6; ++seed) {
        const TriMesh target = scrambled_mesh(seed, 150);
        ASSERT_TRUE(target.is_valid_rectangle_triangulation(51, 41));
        TriMesh dt;
        ASSERT_TRUE(delaunay_triangulate(target.vertices, dt));
        TriMesh full = dt, changed = dt;
        FlipRounds full_rounds, changed_rounds;
        const size_t n_full = plan_flip_rounds(full, target, full_rounds, FlipVisit::AllEdges);
        const size_t n_changed = plan_flip_rounds(changed, target, changed_rounds, FlipVisit::ChangedEdges);
        EXPECT_GT(n_full, 50u);
        EXPECT_EQ(n_full, n_changed);
        EXPECT_EQ(changed.canonical_triangles(), full.canonical_triangles());
        reached += full.canonical_triangles() == target.canonical_triangles();
        ASSERT_GT(changed_rounds.size(), 1u);
        EXPECT_EQ(full_rounds[0], changed_rounds[0]);  // round 0 visits every edge in both
        for (const auto& r : full_rounds) flags_full += r.size();
        for (const auto& r : changed_rounds) flags_changed += r.size();
        // Round trip through the range coder, and the full-round reading of
        // the same stream does not rebuild it (the visit rule is the format).
        std::vector<uint8_t> stream;
        {
            RangeEncoder rc(stream);
            TriMesh work = dt;
            ASSERT_TRUE(encode_flip_rounds(rc, work, changed_rounds, FlipVisit::ChangedEdges));
            EXPECT_EQ(work.tris, changed.tris);
            rc.finish();
        }
        RangeDecoder rd(stream.data(), stream.size());
        TriMesh decoded = dt;
        size_t flips = 0;
        ASSERT_TRUE(decode_flip_rounds(rd, decoded, n_full + 10, flips, FlipVisit::ChangedEdges));
        EXPECT_EQ(flips, n_full);
        EXPECT_EQ(decoded.tris, changed.tris);
        EXPECT_EQ(decoded.nbr, changed.nbr);
        RangeDecoder rd_full(stream.data(), stream.size());
        TriMesh misread = dt;
        const bool ok = decode_flip_rounds(rd_full, misread, n_full + 10, flips, FlipVisit::AllEdges);
        EXPECT_FALSE(ok && misread.tris == changed.tris);
    }
    EXPECT_EQ(reached, 6);
    // Measured 2277 of 3356; on image meshes, where a round flips a few per
    // cent of the edges, the later rounds shrink far more.
    EXPECT_LT(4 * flags_changed, 3 * flags_full) << flags_changed << " of " << flags_full;
}

// The flip rounds visit edges by vertex pair, never by triangle index: the
// decoder's Delaunay mesh may be stored in any order (CGAL's is its own and
// may change between versions) and must still reach the coded mesh.
TEST(FlipRounds, DecodingIgnoresTriangleStorageOrder) {
    std::mt19937 rng(17);
    for (unsigned seed = 1; seed <= 3; ++seed) {
        const TriMesh target = scrambled_mesh(seed, 150);
        TriMesh dt;
        ASSERT_TRUE(delaunay_triangulate(target.vertices, dt));
        for (FlipVisit visit : {FlipVisit::AllEdges, FlipVisit::ChangedEdges}) {
            TriMesh coded = dt;
            FlipRounds rounds;
            const size_t n = plan_flip_rounds(coded, target, rounds, visit);
            ASSERT_GT(n, 50u);
            std::vector<uint8_t> stream;
            {
                RangeEncoder rc(stream);
                TriMesh work = dt;
                ASSERT_TRUE(encode_flip_rounds(rc, work, rounds, visit));
                rc.finish();
            }
            for (int trial = 0; trial < 4; ++trial) {
                TriMesh decoded = gtri_test::storage_shuffled(dt, rng);
                ASSERT_EQ(decoded.canonical_triangles(), dt.canonical_triangles());
                ASSERT_NE(decoded.tris, dt.tris);
                RangeDecoder rd(stream.data(), stream.size());
                size_t flips = 0;
                ASSERT_TRUE(decode_flip_rounds(rd, decoded, n + 10, flips, visit));
                EXPECT_EQ(flips, n) << "seed " << seed << " trial " << trial;
                EXPECT_EQ(decoded.canonical_triangles(), coded.canonical_triangles())
                    << "seed " << seed << " trial " << trial;
            }
        }
    }
}

// The triangulation's adjacency is read off CGAL; it must be exactly what
// build_adjacency() makes of the same triangles (vtri included: find_edge
// starts its walk there, and which triangle it finds fixes storage order).
TEST(Delaunay, AdjacencyFromCgalIsThatOfBuildAdjacency) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
        std::mt19937 rng(seed);
        std::vector<Point> pts = {{0, 0}, {99, 0}, {0, 79}, {99, 79}};
        for (int i = 0; i < 400; ++i) pts.push_back({int(rng() % 100), int(rng() % 80)});
        for (int x = 0; x < 100; x += 3) pts.push_back({x, 40});  // collinear and cocircular runs
        sort_canonical(pts);
        TriMesh m;
        ASSERT_TRUE(cgal_delaunay_triangulate(pts, m));
        TriMesh rebuilt;
        rebuilt.vertices = m.vertices;
        rebuilt.tris = m.tris;
        ASSERT_TRUE(rebuilt.build_adjacency());
        EXPECT_EQ(m.nbr, rebuilt.nbr);
        EXPECT_EQ(m.vtri, rebuilt.vtri);
    }
}

// The four corners of a w x h rectangle and n random points in it, in the
// canonical order, without repeats.
static std::vector<Point> random_canonical_points(int w, int h, int n, std::mt19937& rng) {
    std::vector<Point> pts = {{0, 0}, {w - 1, 0}, {0, h - 1}, {w - 1, h - 1}};
    for (int i = 0; i < n; ++i) pts.push_back({int(rng() % unsigned(w)), int(rng() % unsigned(h))});
    sort_canonical(pts);
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
    return pts;
}

// Points in the canonical (Morton) order are inserted one by one from the
// last one's face, in CGAL blocks cut from an arena at this size; any other
// order goes through CGAL's own spatially sorted insert. Same triangles.
TEST(Delaunay, MortonOrderInsertMatchesCgalsSortedInsertOnALargeSet) {
    std::mt19937 rng(17);
    const std::vector<Point> pts = random_canonical_points(1500, 1000, 60000, rng);
    TriMesh ref;
    ASSERT_TRUE(delaunay_triangulate(pts, ref));
    ASSERT_TRUE(ref.is_valid_rectangle_triangulation(1500, 1000));
    EXPECT_EQ(shuffled_triangles(pts, rng), ref.canonical_triangles());
}

// The decoder triangulates the positions while it decodes them: fed in
// batches of any size, the streaming triangulation is exactly
// delaunay_triangulate's (the same triangles in the same storage order, the
// same adjacency), in order or not; and it can be left unfinished.
TEST(Delaunay, StreamingTriangulationIsDelaunayTriangulatesExactly) {
    std::mt19937 rng(23);
    std::vector<Point> pts = random_canonical_points(1000, 800, 20000, rng);
    std::vector<Point> shuffled = pts;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    for (const std::vector<Point>* input : {&pts, &shuffled}) {
        TriMesh ref;
        ASSERT_TRUE(delaunay_triangulate(*input, ref));
        for (size_t batch : {size_t(0), size_t(1), size_t(1000), size_t(4099)}) {
            StreamingDelaunay s(input->size());
            if (batch > 0)
                for (size_t n = batch; n < input->size(); n += batch) s.publish(input->data(), n);
            TriMesh m;
            ASSERT_TRUE(s.finish(*input, m)) << batch;
            EXPECT_EQ(m.vertices, ref.vertices) << batch;
            EXPECT_EQ(m.tris, ref.tris) << batch;
            EXPECT_EQ(m.nbr, ref.nbr) << batch;
            EXPECT_EQ(m.vtri, ref.vtri) << batch;
        }
    }
    {
        StreamingDelaunay unfinished(pts.size());  // a decoder that met a corrupt stream
        unfinished.publish(pts.data(), pts.size() / 2);
    }
    {
        StreamingDelaunay wrong_count(pts.size() + 1);
        TriMesh m;
        EXPECT_FALSE(wrong_count.finish(pts, m));
    }
    std::vector<Point> line;
    for (int x = 0; x < 100; ++x) line.push_back({x, 0});
    StreamingDelaunay collinear(line.size());
    collinear.publish(line.data(), 50);
    TriMesh m;
    EXPECT_FALSE(collinear.finish(line, m));
}
