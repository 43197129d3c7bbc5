#include "format/wedges.h"

#include <algorithm>
#include <numeric>

namespace gtri {

namespace {

std::array<int32_t, 3> sorted_key(const std::array<int32_t, 3>& t) {
    std::array<int32_t, 3> k = t;
    std::sort(k.begin(), k.end());
    return k;
}

struct UnionFind {
    std::vector<int32_t> parent;
    explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
    int32_t find(int32_t x) {
        while (parent[size_t(x)] != x) x = parent[size_t(x)] = parent[size_t(parent[size_t(x)])];
        return x;
    }
    void join(int32_t a, int32_t b) {
        a = find(a);
        b = find(b);
        if (a != b) parent[size_t(std::max(a, b))] = std::min(a, b);
    }
};

}  // namespace

std::vector<Edge> interior_edges(const TriMesh& m) {
    std::vector<TriMesh::ListedEdge> listed;
    m.list_interior_edges(listed);
    std::vector<Edge> out(listed.size());
    for (size_t k = 0; k < listed.size(); ++k) out[k] = {listed[k].a, listed[k].b};
    return out;
}

Mesh to_mesh_with_sharp_edges(const TriMesh& m, const std::vector<uint8_t>& sharp) {
    Mesh out = m.to_mesh();
    if (sharp.empty()) return out;
    const std::vector<Edge> edges = interior_edges(m);
    for (size_t i = 0; i < sharp.size() && i < edges.size(); ++i)
        if (sharp[i]) out.sharp_edges.push_back(edges[i]);
    return out;
}

Wedges build_wedges(const TriMesh& m, const std::vector<uint8_t>& sharp) {
    const size_t nt = m.tris.size(), nv = m.vertices.size();
    Wedges w;
    w.corner = m.tris;
    w.unknowns = int(nv);
    w.vertex_of.resize(nv);
    std::iota(w.vertex_of.begin(), w.vertex_of.end(), 0);
    if (sharp.empty() || std::none_of(sharp.begin(), sharp.end(), [](uint8_t s) { return s != 0; })) return w;

    // Corners (t, k) -> 3t + k; corners of one vertex meeting across a smooth
    // edge are one wedge. The listing is in sharp-flag order.
    std::vector<TriMesh::ListedEdge> edges;
    m.list_interior_edges(edges);
    UnionFind uf(3 * nt);
    for (size_t e = 0; e < edges.size(); ++e) {
        if (e < sharp.size() && sharp[e]) continue;
        const size_t t = size_t(edges[e].he / 3);
        const int i = edges[e].he % 3;
        const int32_t u = m.nbr[t][size_t(i)];
        const int32_t a = m.tris[t][size_t((i + 1) % 3)], b = m.tris[t][size_t((i + 2) % 3)];
        for (int32_t v : {a, b}) {
            int ku = 0;
            while (m.tris[size_t(u)][size_t(ku)] != v) ++ku;
            int kt = (i + 1) % 3;
            if (m.tris[t][size_t(kt)] != v) kt = (i + 2) % 3;
            uf.join(int32_t(3 * t + size_t(kt)), int32_t(3 * size_t(u) + size_t(ku)));
        }
    }
    // Each wedge's smallest triangle (by sorted vertex triple).
    struct WedgeInfo {
        int32_t vertex, root;
        std::array<int32_t, 3> key;
    };
    std::vector<int32_t> slot(3 * nt, -1);
    std::vector<WedgeInfo> wedges;
    for (size_t t = 0; t < nt; ++t) {
        const auto key = sorted_key(m.tris[t]);
        for (int k = 0; k < 3; ++k) {
            const int32_t r = uf.find(int32_t(3 * t + size_t(k)));
            if (slot[size_t(r)] < 0) {
                slot[size_t(r)] = int32_t(wedges.size());
                wedges.push_back({m.tris[t][k], r, key});
            } else if (key < wedges[size_t(slot[size_t(r)])].key) {
                wedges[size_t(slot[size_t(r)])].key = key;
            }
        }
    }
    std::vector<int32_t> order(wedges.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
        const WedgeInfo &x = wedges[size_t(a)], &y = wedges[size_t(b)];
        return x.vertex != y.vertex ? x.vertex < y.vertex : x.key < y.key;
    });
    std::vector<int32_t> unknown(wedges.size());
    int32_t next = int32_t(nv), prev_vertex = -1;
    for (int32_t i : order) {
        const int32_t v = wedges[size_t(i)].vertex;
        if (v != prev_vertex) {
            unknown[size_t(i)] = v;  // the vertex's first wedge: its primary value
            prev_vertex = v;
        } else {
            unknown[size_t(i)] = next++;
            w.vertex_of.push_back(v);
        }
    }
    w.unknowns = next;
    for (size_t t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k)
            w.corner[t][size_t(k)] = unknown[size_t(slot[size_t(uf.find(int32_t(3 * t + size_t(k))))])];
    return w;
}

namespace {
// Each unknown's list of the other corners of its triangles (with repeats),
// as CSR: out.start, out.list. With earlier_only, only the smaller ones.
void corner_lists(const Wedges& w, bool earlier_only, VertexGraph& out) {
    const size_t n = size_t(w.unknowns);
    std::vector<int32_t>& start = out.start;
    start.assign(n + 1, 0);
    for (const auto& c : w.corner)
        for (int i = 0; i < 3; ++i)
            for (int k = 1; k <= 2; ++k)
                if (!earlier_only || c[(i + k) % 3] < c[i]) ++start[size_t(c[i]) + 1];
    for (size_t v = 0; v < n; ++v) start[v + 1] += start[v];
    out.list.resize(static_cast<size_t>(start[n]));
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (const auto& c : w.corner)
        for (int i = 0; i < 3; ++i)
            for (int k = 1; k <= 2; ++k)
                if (!earlier_only || c[(i + k) % 3] < c[i]) out.list[size_t(fill[size_t(c[i])]++)] = c[(i + k) % 3];
}
}  // namespace

VertexGraph unknown_graph(const Wedges& w) {
    // Each unknown's list sorted (a dozen entries: insertion), deduplicated
    // and moved down in place, so the flat array becomes the graph's list.
    VertexGraph g;
    corner_lists(w, false, g);
    std::vector<int32_t>& all = g.list;
    size_t out = 0, first = 0;
    for (size_t v = 0; v + 1 < g.start.size(); ++v) {
        const size_t last = size_t(g.start[v + 1]);
        for (size_t k = first + 1; k < last; ++k) {
            const int32_t x = all[k];
            size_t j = k;
            for (; j > first && all[j - 1] > x; --j) all[j] = all[j - 1];
            all[j] = x;
        }
        for (size_t k = first; k < last; ++k)
            if (k == first || all[k] != all[k - 1]) all[out++] = all[k];
        first = last;
        g.start[v + 1] = int32_t(out);
    }
    all.resize(out);
    return g;
}

VertexGraph earlier_neighbour_graph(const Wedges& w) {
    // Deduplicated by marking, not sorting.
    VertexGraph g;
    corner_lists(w, true, g);
    std::vector<int32_t>& all = g.list;
    std::vector<int32_t> seen_by(size_t(w.unknowns), -1);
    size_t out = 0, first = 0;
    for (size_t v = 0; v + 1 < g.start.size(); ++v) {
        const size_t last = size_t(g.start[v + 1]);
        for (size_t k = first; k < last; ++k) {
            const int32_t x = all[k];
            if (seen_by[size_t(x)] == int32_t(v)) continue;
            seen_by[size_t(x)] = int32_t(v);
            all[out++] = x;
        }
        first = last;
        g.start[v + 1] = int32_t(out);
    }
    all.resize(out);
    return g;
}

}  // namespace gtri
