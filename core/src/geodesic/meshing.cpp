#include "geodesic/meshing.h"

#include <algorithm>
#include <unordered_map>

#include "common/delaunay.h"
#include "geodesic/sampling.h"

namespace gtri {

namespace {
constexpr int kMaxRepairRounds = 8;

inline uint64_t tri_key(int32_t a, int32_t b, int32_t c) {
    int32_t v[3] = {a, b, c};
    std::sort(v, v + 3);
    return (uint64_t(uint32_t(v[0])) << 42) | (uint64_t(uint32_t(v[1])) << 21) | uint64_t(uint32_t(v[2]));
}
inline uint64_t pair_key(int32_t a, int32_t b) {
    if (a > b) std::swap(a, b);
    return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
}
}  // namespace

FarthestPointMesher::FarthestPointMesher(const MetricField& metric)
    : w_(metric.width), h_(metric.height), lattice_(w_, h_, 0), engine_(metric) {}

FarthestPointMesher::FarthestPointMesher(MetricField&& metric)
    : w_(metric.width), h_(metric.height), lattice_(w_, h_, 0), engine_(std::move(metric)) {}

int32_t FarthestPointMesher::insert_with_border_rule(int32_t p, int32_t label) {
    engine_.set_undo(true);
    engine_.add_seed(p, label);
    const auto& U = engine_.distance();
    const auto& L = engine_.labels();
    int32_t best = -1;
    for (int32_t q : engine_.last_wave()) {
        const int x = q % w_, y = q / w_;
        if ((x == 0 || y == 0 || x == w_ - 1 || y == h_ - 1) && L[size_t(q)] == label && lattice_.holds(x, y) &&
            (best < 0 || U[size_t(q)] < U[size_t(best)] || (U[size_t(q)] == U[size_t(best)] && q < best)))
            best = q;
    }
    if (best < 0 || best == p) {
        engine_.set_undo(false);
        return p;
    }
    // The cell reaches the border: split the encroached border edge instead.
    engine_.undo_last_wave();
    touched_.insert(touched_.end(), engine_.last_wave().begin(), engine_.last_wave().end());
    engine_.set_undo(false);
    engine_.add_seed(best, label);
    return best;
}

void FarthestPointMesher::sample(int count, const std::vector<int32_t>& initial) {
    const int32_t corners[4] = {0, w_ - 1, (h_ - 1) * w_, h_ * w_ - 1};
    engine_.clear();
    order_.assign(corners, corners + 4);
    engine_.add_seeds(order_, {0, 1, 2, 3});
    GridMaxTracker tracker(w_, h_, lattice_.shift);
    const int64_t limit = std::min<int64_t>(count, int64_t(lattice_.coarse_w()) * lattice_.coarse_h());
    for (int32_t p : initial) {
        if (int64_t(order_.size()) >= limit) break;
        p = lattice_.nearest(p);
        if (!(engine_.distance()[size_t(p)] > 0)) continue;
        order_.push_back(insert_with_border_rule(p, int32_t(order_.size())));
    }
    tracker.rebuild(engine_.distance());
    while (int64_t(order_.size()) < limit) {
        const int32_t p = tracker.argmax();
        if (!(engine_.distance()[size_t(p)] > 0)) break;
        touched_.clear();
        const int32_t q = insert_with_border_rule(p, int32_t(order_.size()));
        touched_.insert(touched_.end(), engine_.last_wave().begin(), engine_.last_wave().end());
        order_.push_back(q);
        tracker.update(engine_.distance(), touched_);
    }
    engine_.release_scratch();
}

bool FarthestPointMesher::dual(const std::vector<int32_t>& seeds, TriMesh& out, std::vector<int32_t>& bad) {
    const auto& L = engine_.labels();
    const auto& U = engine_.distance();
    out.vertices.resize(seeds.size());
    for (size_t i = 0; i < seeds.size(); ++i) out.vertices[i] = {seeds[i] % w_, seeds[i] / w_};
    const auto& P = out.vertices;
    std::unordered_map<uint64_t, std::array<int32_t, 3>> tris;
    tris.reserve(seeds.size() * 3);
    std::vector<std::array<int32_t, 5>> quads;  // four labels + window pixel
    auto positive = [&](int32_t a, int32_t b, int32_t c) { return orient(P[size_t(a)], P[size_t(b)], P[size_t(c)]) > 0; };
    for (int y = 0; y + 1 < h_; ++y)
        for (int x = 0; x + 1 < w_; ++x) {
            const size_t i = size_t(y) * w_ + x;
            // Window corners in cyclic order: TL, TR, BR, BL (positive orientation).
            int32_t l[4] = {L[i], L[i + 1], L[i + 1 + size_t(w_)], L[i + size_t(w_)]};
            int32_t c[4];
            int n = 0;
            for (int k = 0; k < 4; ++k)
                if (l[k] != l[(k + 3) % 4]) c[n++] = l[k];
            if (n < 3) continue;
            const int32_t window = int32_t(i + 1 + size_t(w_));  // a pixel at the Voronoi vertex
            if (n == 3) {
                if (tris.count(tri_key(c[0], c[1], c[2]))) continue;
                if (positive(c[0], c[1], c[2])) tris[tri_key(c[0], c[1], c[2])] = {c[0], c[1], c[2]};
                else bad.push_back(window);  // inverted or flat
                continue;
            }
            // Four cells (or a saddle a,b,a,c): two triangles, the diagonal that
            // keeps both positive, the shorter one if both do.
            if (c[0] == c[2] || c[1] == c[3]) {
                // Saddle: three cells meet twice; one triangle, oriented by position.
                const int32_t a = c[0], b = c[1], d = c[0] == c[2] ? c[3] : c[2];
                if (tris.count(tri_key(a, b, d))) continue;
                if (positive(a, b, d)) tris[tri_key(a, b, d)] = {a, b, d};
                else if (positive(a, d, b)) tris[tri_key(a, b, d)] = {a, d, b};
                else bad.push_back(window);
                continue;
            }
            quads.push_back({c[0], c[1], c[2], c[3], window});
        }
    // Four-cell Voronoi vertices second: take the diagonal a neighbouring
    // window already implies, else the one that keeps both triangles
    // positive, the shorter if both do.
    for (const auto& q : quads) {
        const int32_t* c = q.data();
        const bool A = positive(c[0], c[1], c[2]) && positive(c[0], c[2], c[3]);
        const bool B = positive(c[1], c[2], c[3]) && positive(c[1], c[3], c[0]);
        const bool hintA = tris.count(tri_key(c[0], c[1], c[2])) || tris.count(tri_key(c[0], c[2], c[3]));
        const bool hintB = tris.count(tri_key(c[1], c[2], c[3])) || tris.count(tri_key(c[1], c[3], c[0]));
        bool useA = A, useB = B;
        if (A && B) {
            if (hintA != hintB) {
                useA = hintA;
                useB = hintB;
            } else {
                auto len2 = [&](int32_t u, int32_t v) {
                    int64_t dx = P[size_t(u)][0] - P[size_t(v)][0], dy = P[size_t(u)][1] - P[size_t(v)][1];
                    return dx * dx + dy * dy;
                };
                useA = len2(c[0], c[2]) <= len2(c[1], c[3]);
                useB = !useA;
            }
        }
        if (useA) {
            tris.emplace(tri_key(c[0], c[1], c[2]), std::array<int32_t, 3>{c[0], c[1], c[2]});
            tris.emplace(tri_key(c[0], c[2], c[3]), std::array<int32_t, 3>{c[0], c[2], c[3]});
        } else if (useB) {
            tris.emplace(tri_key(c[1], c[2], c[3]), std::array<int32_t, 3>{c[1], c[2], c[3]});
            tris.emplace(tri_key(c[1], c[3], c[0]), std::array<int32_t, 3>{c[1], c[3], c[0]});
        } else {
            bad.push_back(q[4]);
        }
    }
    out.tris.clear();
    out.tris.reserve(tris.size());
    for (const auto& kv : tris) out.tris.push_back(kv.second);
    std::sort(out.tris.begin(), out.tris.end());  // deterministic order

    // Isolated vertices, holes and overlaps: collect cell pairs whose shared
    // boundary should hold a repair point.
    std::vector<int> uses(seeds.size(), 0);
    std::unordered_map<uint64_t, int> edge_count;
    for (const auto& t : out.tris)
        for (int k = 0; k < 3; ++k) {
            ++uses[size_t(t[size_t(k)])];
            ++edge_count[pair_key(t[size_t(k)], t[size_t((k + 1) % 3)])];
        }
    std::unordered_map<uint64_t, char> wanted_pairs;  // cell pairs to repair on
    std::vector<char> isolated(seeds.size(), 0);
    for (size_t v = 0; v < seeds.size(); ++v) isolated[v] = uses[v] == 0;
    for (const auto& e : edge_count) {
        int32_t a = int32_t(e.first >> 32), b = int32_t(uint32_t(e.first));
        const Point& p = P[size_t(a)];
        const Point& q = P[size_t(b)];
        bool on_side = (p[0] == q[0] && (p[0] == 0 || p[0] == w_ - 1)) || (p[1] == q[1] && (p[1] == 0 || p[1] == h_ - 1));
        if (e.second > 2 || (e.second == 1 && !on_side)) wanted_pairs[e.first] = 1;
    }
    bool any_isolated = std::find(isolated.begin(), isolated.end(), 1) != isolated.end();
    if (any_isolated || !wanted_pairs.empty()) {
        // Nearest point (to the seed of the first cell) on each wanted cell
        // boundary; for isolated cells, on any boundary of the cell.
        std::unordered_map<uint64_t, int32_t> best_pair;
        std::vector<int32_t> best_iso(seeds.size(), -1);
        for (int y = 0; y < h_; ++y)
            for (int x = 0; x < w_; ++x) {
                const int32_t i = y * w_ + x;
                const int32_t a = L[size_t(i)];
                const int nx[2] = {x + 1, x}, ny[2] = {y, y + 1};
                for (int k = 0; k < 2; ++k) {
                    if (nx[k] >= w_ || ny[k] >= h_) continue;
                    const int32_t j = ny[k] * w_ + nx[k];
                    const int32_t b = L[size_t(j)];
                    if (a == b) continue;
                    // The pixel of the pair nearer to its own seed.
                    for (int32_t px : {i, j}) {
                        int32_t own = L[size_t(px)];
                        if (isolated[size_t(own)] && (best_iso[size_t(own)] < 0 || U[size_t(px)] < U[size_t(best_iso[size_t(own)])]))
                            best_iso[size_t(own)] = px;
                    }
                    auto it = wanted_pairs.find(pair_key(a, b));
                    if (it != wanted_pairs.end()) {
                        int32_t px = U[size_t(i)] < U[size_t(j)] ? j : i;  // the farther of the two from its seed
                        auto jt = best_pair.find(it->first);
                        if (jt == best_pair.end() || U[size_t(px)] < U[size_t(jt->second)]) best_pair[it->first] = px;
                    }
                }
            }
        for (size_t v = 0; v < seeds.size(); ++v)
            if (isolated[v] && best_iso[v] >= 0) bad.push_back(best_iso[v]);
        std::vector<std::pair<uint64_t, int32_t>> pairs(best_pair.begin(), best_pair.end());
        std::sort(pairs.begin(), pairs.end());
        for (const auto& pr : pairs) bad.push_back(pr.second);
    }
    std::sort(bad.begin(), bad.end());
    bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
    if (!bad.empty()) return false;
    if (!out.build_adjacency()) return false;
    return out.is_valid_rectangle_triangulation(w_, h_);
}

namespace {
// Brings the dual's edges into a valid triangulation by flips, as in
// constrained Delaunay edge insertion (Sloan 1993): the edges crossing the
// wanted segment are flipped (when their quadrilateral is convex) until none
// is left. Recovered edges are locked; a wanted edge that crosses a locked one,
// or passes through a vertex, is skipped. The mesh stays valid throughout.
class EdgeRecovery {
public:
    explicit EdgeRecovery(TriMesh& m) : m_(m) {}

    bool locked(int32_t a, int32_t b) const { return locked_.count(pair_key(a, b)) != 0; }
    void lock(int32_t a, int32_t b) { locked_[pair_key(a, b)] = 1; }

    // Edges crossing segment a-b, walking from a; false if blocked (a locked
    // edge or a vertex on the segment).
    bool crossings(int32_t a, int32_t b, std::vector<std::pair<int32_t, int32_t>>& out) {
        out.clear();
        const auto& P = m_.vertices;
        auto third = [&](int t, int32_t u, int32_t v) {
            for (int k = 0; k < 3; ++k) {
                int32_t x = m_.tris[size_t(t)][size_t(k)];
                if (x != u && x != v) return x;
            }
            return int32_t(-1);
        };
        // The triangle (a, c, d) of a's fan whose angle at a holds b.
        m_.neighbors(a, nb_);
        int32_t right = -1, left = -1, prev = -1;
        for (int32_t c : nb_) {
            if (orient(P[size_t(a)], P[size_t(b)], P[size_t(c)]) == 0) {
                int64_t dot = int64_t(P[size_t(c)][0] - P[size_t(a)][0]) * (P[size_t(b)][0] - P[size_t(a)][0]) +
                              int64_t(P[size_t(c)][1] - P[size_t(a)][1]) * (P[size_t(b)][1] - P[size_t(a)][1]);
                if (dot > 0) return false;  // c lies on the segment
            }
            int t, i;
            if (!m_.find_edge(a, c, t, i)) continue;
            for (int side = 0; side < 2 && prev < 0; ++side) {
                int tt = side == 0 ? t : m_.nbr[size_t(t)][size_t(i)];
                if (tt < 0) continue;
                const auto& T = m_.tris[size_t(tt)];
                int ka = 0;
                while (ka < 3 && T[size_t(ka)] != a) ++ka;
                if (ka == 3 || T[size_t((ka + 1) % 3)] != c) continue;
                const int32_t d = T[size_t((ka + 2) % 3)];
                if (orient(P[size_t(a)], P[size_t(c)], P[size_t(b)]) > 0 &&
                    orient(P[size_t(a)], P[size_t(b)], P[size_t(d)]) > 0) {
                    right = c;
                    left = d;
                    prev = tt;
                }
            }
            if (prev >= 0) break;
        }
        if (prev < 0) return false;
        for (size_t guard = 0; guard <= m_.tris.size(); ++guard) {
            if (locked(right, left)) return false;
            out.push_back({right, left});
            int t, i;
            if (!m_.find_edge(right, left, t, i)) return false;
            int next = t == prev ? m_.nbr[size_t(t)][size_t(i)] : t;
            if (next < 0) return false;
            const int32_t e = third(next, right, left);
            if (e == b) return true;
            const int64_t o = orient(P[size_t(a)], P[size_t(b)], P[size_t(e)]);
            if (o == 0) return false;  // a vertex on the segment
            if (o > 0) left = e;
            else right = e;
            prev = next;
        }
        return false;
    }

    static bool cross(const std::vector<Point>& P, int32_t p, int32_t q, int32_t a, int32_t b) {
        const int64_t o1 = orient(P[size_t(a)], P[size_t(b)], P[size_t(p)]);
        const int64_t o2 = orient(P[size_t(a)], P[size_t(b)], P[size_t(q)]);
        const int64_t o3 = orient(P[size_t(p)], P[size_t(q)], P[size_t(a)]);
        const int64_t o4 = orient(P[size_t(p)], P[size_t(q)], P[size_t(b)]);
        return ((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0));
    }

    bool insert(int32_t a, int32_t b) {
        if (locked(a, b)) return true;
        m_.neighbors(a, nb_);
        if (std::binary_search(nb_.begin(), nb_.end(), b)) {
            lock(a, b);
            return true;
        }
        std::vector<std::pair<int32_t, int32_t>> queue;
        if (!crossings(a, b, queue) || queue.empty()) return false;
        size_t budget = 64 * queue.size() + 64;
        for (size_t k = 0; k < queue.size() && budget > 0; ++k, --budget) {
            auto [c, d] = queue[k];
            int t, i;
            if (!m_.find_edge(c, d, t, i)) continue;  // already flipped away
            if (!m_.can_flip(t, i)) {
                queue.push_back({c, d});
                continue;
            }
            m_.flip(t, i);
            int32_t p = m_.tris[size_t(t)][0], q = m_.tris[size_t(t)][2];
            if ((p == a && q == b) || (p == b && q == a)) break;
            if (cross(m_.vertices, p, q, a, b)) queue.push_back({p, q});
        }
        m_.neighbors(a, nb_);
        if (std::binary_search(nb_.begin(), nb_.end(), b)) {
            lock(a, b);
            return true;
        }
        return false;
    }

private:
    TriMesh& m_;
    std::unordered_map<uint64_t, char> locked_;
    std::vector<int32_t> nb_;
};
}  // namespace

static int recover_edges(TriMesh& mesh, const std::vector<std::array<int32_t, 3>>& dual_tris) {
    std::vector<std::pair<int32_t, int32_t>> want;
    for (const auto& t : dual_tris)
        for (int k = 0; k < 3; ++k) want.push_back(std::minmax(t[size_t(k)], t[size_t((k + 1) % 3)]));
    std::sort(want.begin(), want.end());
    want.erase(std::unique(want.begin(), want.end()), want.end());
    EdgeRecovery rec(mesh);
    int recovered = 0;
    for (const auto& e : want) recovered += rec.insert(e.first, e.second) ? 1 : 0;
    return recovered;
}

MeshingResult FarthestPointMesher::mesh(int m, bool repairs_allowed) {
    MeshingResult r;
    m = std::min<int>(m, int(order_.size()));
    std::vector<int32_t> seeds(order_.begin(), order_.begin() + m);
    std::vector<int32_t> labels(static_cast<size_t>(m));
    for (int i = 0; i < m; ++i) labels[size_t(i)] = i;
    engine_.clear();
    engine_.add_seeds(seeds, labels);
    engine_.release_scratch();
    r.samples = m;
    // Each round may add at most this many repair points, so a bad region
    // cannot blow the vertex budget up.
    const size_t per_round = std::max<size_t>(8, size_t(m) / 16);
    const int max_repairs = repairs_allowed ? std::max(8, m / 10) : 0;
    size_t last_bad = SIZE_MAX;
    std::vector<std::array<int32_t, 3>> dual_tris;
    for (int round = 0; round < kMaxRepairRounds; ++round) {
        std::vector<int32_t> bad;
        if (dual(seeds, r.mesh, bad)) return r;
        dual_tris = r.mesh.tris;
        // Repairs that do not shrink the defect list only spend vertices.
        if (bad.empty() || r.repairs >= max_repairs || bad.size() >= last_bad) break;
        last_bad = bad.size();
        size_t added = 0;
        for (int32_t b : bad) {
            if (added >= per_round || r.repairs + int(added) >= max_repairs) break;
            b = lattice_.nearest(b);
            if (!(engine_.distance()[size_t(b)] > 0)) continue;  // already a vertex
            touched_.clear();
            seeds.push_back(insert_with_border_rule(b, int32_t(seeds.size())));
            ++added;
        }
        r.repairs += int(added);
        if (added == 0) break;
    }
    // Never emit an invalid mesh: the Delaunay triangulation of the same
    // vertices, flipped towards as many of the dual's edges as it takes.
    std::vector<Point> pts(seeds.size());
    for (size_t i = 0; i < seeds.size(); ++i) pts[i] = {seeds[i] % w_, seeds[i] / w_};
    r.fallback = true;
    delaunay_triangulate(pts, r.mesh);
    r.recovered_edges = recover_edges(r.mesh, dual_tris);
    return r;
}

MeshingResult FarthestPointMesher::mesh_exact(int n) {
    n = std::min<int>(n, int(order_.size()));
    // Repairs add vertices: sample fewer so that the total comes out at n.
    int m = n;
    for (int attempt = 0; attempt < 3; ++attempt) {
        MeshingResult r = mesh(m, true);
        const int total = int(r.mesh.vertices.size());
        if (total == n) return r;
        if (total < n || m <= 4) break;
        m -= total - n;
        if (m < 4) break;
    }
    return mesh(n, false);
}

}  // namespace gtri
