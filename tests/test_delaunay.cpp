#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "delaunay.h"
#include "position_coder.h"

using namespace gtri;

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
    for (int trial = 0; trial < 10; ++trial) {
        // Same indices, different insertion order: permute, triangulate, map back.
        std::vector<int> perm(pts.size());
        for (size_t i = 0; i < perm.size(); ++i) perm[i] = int(i);
        std::shuffle(perm.begin(), perm.end(), rng);
        std::vector<Point> shuffled(pts.size());
        for (size_t i = 0; i < perm.size(); ++i) shuffled[i] = pts[size_t(perm[i])];
        TriMesh m;
        ASSERT_TRUE(delaunay_triangulate(shuffled, m));
        // Re-index back to the canonical numbering, then re-run the canonical
        // flips (ties are broken by index, so numbering matters).
        TriMesh back;
        back.vertices = pts;
        for (auto t : m.tris) back.tris.push_back({perm[size_t(t[0])], perm[size_t(t[1])], perm[size_t(t[2])]});
        ASSERT_TRUE(back.build_adjacency());
        lawson_to_delaunay(back);
        EXPECT_EQ(back.canonical_triangles(), ref_tris) << "trial " << trial;
    }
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
