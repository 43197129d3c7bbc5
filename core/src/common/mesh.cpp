#include "common/mesh.h"

#include <algorithm>

namespace gtri {

bool TriMesh::build_adjacency() {
    const size_t nt = tris.size(), nv = vertices.size();
    nbr.assign(nt, {-1, -1, -1});
    for (const auto& T : tris)
        for (int32_t v : T)
            if (v < 0 || size_t(v) >= nv) return false;
    // Directed half-edges a -> b bucketed by a; the twin of a -> b is the
    // b -> a in b's bucket (a few entries), so no global sort is needed.
    std::vector<int32_t> start(nv + 1, 0);
    for (const auto& T : tris)
        for (int i = 0; i < 3; ++i) ++start[size_t(T[(i + 1) % 3]) + 1];
    for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    std::vector<std::pair<int32_t, int32_t>> half(nt * 3);  // (b, half-edge 3t + i)
    for (size_t t = 0; t < nt; ++t)
        for (int i = 0; i < 3; ++i)
            half[size_t(fill[size_t(tris[t][(i + 1) % 3])]++)] = {tris[t][(i + 2) % 3], int32_t(t * 3 + size_t(i))};
    for (size_t a = 0; a < nv; ++a)
        for (int32_t k = start[a]; k < start[a + 1]; ++k) {
            const int32_t b = half[size_t(k)].first, h = half[size_t(k)].second;
            for (int32_t j = start[a]; j < k; ++j)
                if (half[size_t(j)].first == b) return false;  // same direction twice
            for (int32_t j = start[size_t(b)]; j < start[size_t(b) + 1]; ++j)
                if (half[size_t(j)].first == int32_t(a)) {
                    nbr[size_t(h / 3)][size_t(h % 3)] = half[size_t(j)].second / 3;
                    break;
                }
        }
    vtri.assign(nv, -1);
    for (size_t t = 0; t < nt; ++t)
        for (int v : tris[t]) vtri[size_t(v)] = int32_t(t);
    return true;
}

bool TriMesh::quad(int t, int i, Quad& q) const {
    const int u = nbr[size_t(t)][size_t(i)];
    if (u < 0) return false;
    int j = 0;
    while (j < 3 && nbr[size_t(u)][size_t(j)] != t) ++j;
    if (j == 3) return false;
    const auto& T = tris[size_t(t)];
    q = {t, i, u, j, T[size_t(i)], T[size_t((i + 1) % 3)], T[size_t((i + 2) % 3)], tris[size_t(u)][size_t(j)]};
    return true;
}

bool TriMesh::is_strictly_convex(const Quad& q) const {
    // Quad a, b, d, c: the new diagonal (a, d) must leave both triangles positive.
    const Point &a = vertices[size_t(q.a)], &d = vertices[size_t(q.d)];
    return orient(a, vertices[size_t(q.b)], d) > 0 && orient(a, d, vertices[size_t(q.c)]) > 0;
}

bool TriMesh::can_flip(int t, int i) const {
    Quad q;
    return quad(t, i, q) && is_strictly_convex(q);
}

void TriMesh::flip(int t, int i, std::vector<std::array<uint8_t, 3>>& tag, uint8_t diagonal) {
    // The outer edges' tags before the flip, then in the slots flip() puts
    // those edges in: t = (a, b, d) holds (b, d), (d, a), (a, b); u = (a, d,
    // c) holds (d, c), (c, a), (a, d). In u = (d, c, b) from corner j, edge
    // (d, c) is opposite b at j + 2 and edge (b, d) opposite c at j + 1.
    const int u = nbr[size_t(t)][size_t(i)];
    int j = 0;
    while (nbr[size_t(u)][size_t(j)] != t) ++j;
    const uint8_t ab = tag[size_t(t)][size_t((i + 2) % 3)], ca = tag[size_t(t)][size_t((i + 1) % 3)];
    const uint8_t dc = tag[size_t(u)][size_t((j + 2) % 3)], bd = tag[size_t(u)][size_t((j + 1) % 3)];
    flip(t, i);
    tag[size_t(t)] = {bd, diagonal, ab};
    tag[size_t(u)] = {dc, ca, diagonal};
}

void TriMesh::flip(int t, int i) {
    int u = nbr[t][i];
    auto T = tris[t];
    int a = T[i], b = T[(i + 1) % 3], c = T[(i + 2) % 3];
    int j = 0;
    while (nbr[u][j] != t) ++j;
    int d = tris[u][j];
    // Neighbours across the outer edges, before the flip.
    int n_ab = nbr[t][(i + 2) % 3];   // edge (a, b) is opposite c
    int n_ca = nbr[t][(i + 1) % 3];   // edge (c, a) is opposite b
    // In u = (d, c, b) order starting at d: edge (d,c) opp b, edge (b,d) opp c.
    int bu = -1, cu = -1;
    for (int k = 0; k < 3; ++k) {
        if (tris[u][k] == b) bu = k;
        if (tris[u][k] == c) cu = k;
    }
    int n_dc = nbr[u][bu];  // edge (d, c) is opposite b in u
    int n_bd = nbr[u][cu];  // edge (b, d) is opposite c in u
    tris[t] = {a, b, d};
    tris[u] = {a, d, c};
    // t = (a, b, d): opp a = (b, d) -> n_bd; opp b = (d, a) -> u; opp d = (a, b) -> n_ab
    nbr[t] = {n_bd, u, n_ab};
    // u = (a, d, c): opp a = (d, c) -> n_dc; opp d = (c, a) -> n_ca; opp c = (a, d) -> t
    nbr[u] = {n_dc, n_ca, t};
    auto relink = [&](int n, int from, int to) {
        if (n < 0) return;
        for (int k = 0; k < 3; ++k)
            if (nbr[n][k] == from) { nbr[n][k] = to; return; }
    };
    relink(n_bd, u, t);
    relink(n_ca, t, u);
    vtri[size_t(a)] = t;
    vtri[size_t(b)] = t;
    vtri[size_t(d)] = t;
    vtri[size_t(c)] = u;
}

// Walks the fan of v: calls f(triangle, index of v in it) for each incident
// triangle, turning one way until the start or the border, then the other.
template <class F>
static void for_each_fan_triangle(const TriMesh& m, int v, F&& f) {
    int start = m.vtri[size_t(v)];
    if (start < 0) return;
    auto index_of = [&](int t) {
        for (int k = 0; k < 3; ++k)
            if (m.tris[size_t(t)][k] == v) return k;
        return -1;
    };
    int t = start;
    // Bounded by the triangle count, so a corrupt mesh cannot loop forever.
    for (size_t guard = 0; guard <= m.tris.size(); ++guard) {
        int k = index_of(t);
        if (k < 0) return;
        f(t, k);
        int next = m.nbr[size_t(t)][(k + 1) % 3];  // across edge (c, v)
        if (next == start) return;
        if (next < 0) break;
        t = next;
    }
    t = start;
    for (size_t guard = 0; guard <= m.tris.size(); ++guard) {
        int k = index_of(t);
        if (k < 0) return;
        int prev = m.nbr[size_t(t)][(k + 2) % 3];  // across edge (v, b)
        if (prev < 0 || prev == start) return;
        t = prev;
        int kp = index_of(t);
        if (kp < 0) return;
        f(t, kp);
    }
}

bool TriMesh::find_edge(int a, int b, int& t, int& i) const {
    if (a < 0 || size_t(a) >= vtri.size()) return false;
    bool found = false;
    for_each_fan_triangle(*this, a, [&](int tt, int k) {
        if (found) return;
        const auto& T = tris[size_t(tt)];
        if (T[(k + 1) % 3] == b) { t = tt; i = (k + 2) % 3; found = true; }
        else if (T[(k + 2) % 3] == b) { t = tt; i = (k + 1) % 3; found = true; }
    });
    return found;
}

void TriMesh::list_interior_edges(std::vector<ListedEdge>& out) const {
    // Counting sort on a, then each bucket (a vertex's few larger
    // neighbours) by insertion on b.
    std::vector<int32_t> start(vertices.size() + 1, 0);
    size_t n = 0;
    for (size_t t = 0; t < tris.size(); ++t)
        for (int i = 0; i < 3; ++i) {
            const int32_t u = nbr[t][i];
            if (u < 0 || size_t(u) < t) continue;  // boundary, or seen from the other side
            ++start[size_t(std::min(tris[t][(i + 1) % 3], tris[t][(i + 2) % 3])) + 1];
            ++n;
        }
    for (size_t v = 0; v < vertices.size(); ++v) start[v + 1] += start[v];
    out.resize(n);
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (size_t t = 0; t < tris.size(); ++t)
        for (int i = 0; i < 3; ++i) {
            const int32_t u = nbr[t][i];
            if (u < 0 || size_t(u) < t) continue;
            const int32_t p = tris[t][(i + 1) % 3], q = tris[t][(i + 2) % 3];
            const int32_t a = std::min(p, q);
            out[size_t(fill[size_t(a)]++)] = {a, std::max(p, q), int32_t(3 * t + size_t(i))};
        }
    for (size_t v = 0; v < vertices.size(); ++v)
        for (int32_t k = start[v] + 1; k < start[v + 1]; ++k) {
            const ListedEdge e = out[size_t(k)];
            int32_t j = k;
            for (; j > start[v] && out[size_t(j - 1)].b > e.b; --j) out[size_t(j)] = out[size_t(j - 1)];
            out[size_t(j)] = e;
        }
}

std::vector<uint8_t> TriMesh::border_vertices() const {
    std::vector<uint8_t> on_border(vertices.size(), 0);
    for (size_t t = 0; t < tris.size(); ++t)
        for (int i = 0; i < 3; ++i)
            if (nbr[t][i] < 0) {
                on_border[size_t(tris[t][(i + 1) % 3])] = 1;
                on_border[size_t(tris[t][(i + 2) % 3])] = 1;
            }
    return on_border;
}

// The answer must be the very triangle find_edge returns: which of the pair
// a flip starts from decides the triangles' storage order, and with it the
// rendering's rounding, so both coders must agree with old files. find_edge
// walks a's fan from vtri[a] forwards (across edge (a, T[k+2]), k the index
// of a in T) and stops at the first triangle holding b. Around an inner
// vertex the fan is a cycle in which the triangle with b at k+2 comes just
// before the one with b at k+1: the walk meets it first unless it starts on
// the other. Border fans are open and left to find_edge.
bool TriMesh::find_listed_edge(const ListedEdge& e, const std::vector<uint8_t>& on_border, int& t, int& i) const {
    const int t0 = e.he / 3, i0 = e.he % 3;
    const auto& T = tris[size_t(t0)];
    const int32_t p = T[(i0 + 1) % 3], q = T[(i0 + 2) % 3];
    const bool still_here = (p == e.a && q == e.b) || (p == e.b && q == e.a);
    if (!still_here || on_border[size_t(e.a)]) return find_edge(e.a, e.b, t, i);
    const int t1 = nbr[size_t(t0)][i0];
    const int b_after_a = p == e.a ? t0 : t1;   // b at k+1
    const int b_before_a = p == e.a ? t1 : t0;  // b at k+2
    t = vtri[size_t(e.a)] == b_after_a ? b_after_a : b_before_a;
    const auto& F = tris[size_t(t)];
    int k = 0;
    while (F[k] != e.a) ++k;
    i = F[(k + 1) % 3] == e.b ? (k + 2) % 3 : (k + 1) % 3;
    return true;
}

void TriMesh::vertex_triangles(std::vector<uint32_t>& start, std::vector<int32_t>& list) const {
    start.assign(vertices.size() + 1, 0);
    for (const auto& T : tris)
        for (int32_t v : T) ++start[size_t(v) + 1];
    for (size_t v = 0; v < vertices.size(); ++v) start[v + 1] += start[v];
    list.resize(start.back());
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t t = 0; t < tris.size(); ++t)
        for (int32_t v : tris[t]) list[fill[size_t(v)]++] = int32_t(t);
}

void TriMesh::neighbors(int v, std::vector<int32_t>& out) const {
    out.clear();
    if (v < 0 || size_t(v) >= vtri.size()) return;
    for_each_fan_triangle(*this, v, [&](int t, int k) {
        out.push_back(tris[size_t(t)][(k + 1) % 3]);
        out.push_back(tris[size_t(t)][(k + 2) % 3]);
    });
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
}

// The corner holding the triangle's smallest vertex.
static int smallest_corner(const std::array<int32_t, 3>& T) {
    return T[1] < T[0] ? (T[2] < T[1] ? 2 : 1) : (T[2] < T[0] ? 2 : 0);
}

std::vector<std::array<int32_t, 3>> TriMesh::canonical_triangles() const {
    std::vector<std::array<int32_t, 3>> out = tris;
    for (auto& t : out) std::rotate(t.begin(), t.begin() + smallest_corner(t), t.end());
    std::sort(out.begin(), out.end());
    return out;
}

void TriMesh::rotate_to_smallest_vertex() {
    for (size_t t = 0; t < tris.size(); ++t) {
        const int k = smallest_corner(tris[t]);
        if (k == 0) continue;
        std::rotate(tris[t].begin(), tris[t].begin() + k, tris[t].end());
        std::rotate(nbr[t].begin(), nbr[t].begin() + k, nbr[t].end());
    }
}

Mesh TriMesh::to_mesh() const {
    Mesh m;
    m.vertices = vertices;
    m.triangles = canonical_triangles();
    return m;
}

int TriMesh::boundary_vertex_count() const {
    int n = 0;
    for (size_t t = 0; t < tris.size(); ++t)
        for (int i = 0; i < 3; ++i)
            if (nbr[t][i] < 0) ++n;  // boundary edges = boundary vertices on a disc
    return n;
}

bool TriMesh::is_valid_rectangle_triangulation(int w, int h) const {
    if (vertices.size() < 4 || tris.empty()) return false;
    TriMesh copy = *this;
    if (!copy.build_adjacency()) return false;
    std::vector<char> used(vertices.size(), 0);
    size_t edges2 = 0, boundary = 0;
    for (size_t t = 0; t < tris.size(); ++t) {
        const auto& T = tris[t];
        for (int i = 0; i < 3; ++i) {
            if (T[i] < 0 || size_t(T[i]) >= vertices.size()) return false;
            used[size_t(T[i])] = 1;
        }
        if (orient(vertices[T[0]], vertices[T[1]], vertices[T[2]]) <= 0) return false;
        for (int i = 0; i < 3; ++i) {
            if (copy.nbr[t][i] < 0) {
                ++boundary;
                const Point& p = vertices[T[(i + 1) % 3]];
                const Point& q = vertices[T[(i + 2) % 3]];
                bool on_side = (p[0] == q[0] && (p[0] == 0 || p[0] == w - 1)) ||
                               (p[1] == q[1] && (p[1] == 0 || p[1] == h - 1));
                if (!on_side) return false;
            }
            edges2 += copy.nbr[t][i] < 0 ? 2 : 1;
        }
    }
    for (const Point& p : vertices)
        if (p[0] < 0 || p[1] < 0 || p[0] >= w || p[1] >= h) return false;
    for (char u : used)
        if (!u) return false;
    long V = long(vertices.size()), E = long(edges2 / 2), F = long(tris.size());
    if (V - E + F != 1) return false;
    // Total area must be the rectangle's: no overlaps given positive orientation
    // and a manifold disc with the rectangle as boundary.
    int64_t area2 = 0;
    for (const auto& T : tris) area2 += orient(vertices[T[0]], vertices[T[1]], vertices[T[2]]);
    return area2 == int64_t(2) * (w - 1) * (h - 1) && boundary > 0;
}

}  // namespace gtri
