#include "format/flip_coder.h"

#include <algorithm>
#include <memory>
#include <vector>

namespace gtri {

namespace {
constexpr int kMaxRounds = 64;

inline uint64_t pair_key(int32_t a, int32_t b) {
    if (a > b) std::swap(a, b);
    return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
}

inline int bit_length(int64_t v) { return v > 0 ? 64 - __builtin_clzll(uint64_t(v)) : 0; }

// A set of edge keys by open addressing (the planner asks it about two
// edges for every visited edge).
class EdgeSet {
public:
    void clear() {
        for (size_t k : used_) slot_[k] = kEmpty;
        used_.clear();
    }
    void insert(uint64_t key) {
        if (2 * (used_.size() + 1) > slot_.size()) grow();
        size_t k = probe(key);
        if (slot_[k] == kEmpty) { slot_[k] = key; used_.push_back(k); }
    }
    size_t count(uint64_t key) const { return slot_.empty() ? 0 : slot_[probe(key)] == key ? 1 : 0; }

private:
    static constexpr uint64_t kEmpty = ~uint64_t(0);
    size_t probe(uint64_t key) const {
        const size_t mask = slot_.size() - 1;
        size_t k = size_t((key * 0x9E3779B97F4A7C15ull) >> 20) & mask;
        while (slot_[k] != kEmpty && slot_[k] != key) k = (k + 1) & mask;
        return k;
    }
    void grow() {
        std::vector<uint64_t> keys;
        keys.reserve(used_.size());
        for (size_t k : used_) keys.push_back(slot_[k]);
        slot_.assign(std::max<size_t>(64, 2 * slot_.size()), kEmpty);
        used_.clear();
        for (uint64_t key : keys) {
            size_t k = probe(key);
            slot_[k] = key;
            used_.push_back(k);
        }
    }
    std::vector<uint64_t> slot_;
    std::vector<size_t> used_;
};

struct FlipContext {
    BitModel flag[2][3][5];
};

// The rounds' working state: the listed edges, which half-edges this round's
// flips created (tag == stamp(), carried along by TriMesh::flip), which
// vertices lie on the border (flips never change the border edges), and for
// FlipVisit::ChangedEdges the edges whose quadrilateral this round changed,
// each with a half-edge that held it (a hint for find_listed_edge).
struct RoundState {
    FlipVisit visit;
    int round = 0;  // rounds started: round r (from 0) runs with round == r + 1
    std::vector<TriMesh::ListedEdge> edges;
    std::vector<std::array<uint8_t, 3>> created;
    std::vector<uint8_t> on_border;
    struct Changed {
        uint64_t key;
        int32_t he;
    };
    std::vector<Changed> changed, visiting;
    // The tag of the edges the running round creates (rounds <= 64, so it
    // fits; 0, the tags' start, is no round's).
    uint8_t stamp() const { return uint8_t(round); }
    RoundState(const TriMesh& m, FlipVisit v)
        : visit(v), created(m.tris.size(), {0, 0, 0}), on_border(m.border_vertices()) {}
    // Of the quadrilateral's four outer edges (every edge of t and u but the
    // shared one), how many this round's flips created.
    int created_sides(const TriMesh::Quad& q) const {
        const auto &ct = created[size_t(q.t)], &cu = created[size_t(q.u)];
        const uint8_t now = stamp();
        return int(ct[size_t((q.i + 1) % 3)] == now) + int(ct[size_t((q.i + 2) % 3)] == now) +
               int(cu[size_t((q.j + 1) % 3)] == now) + int(cu[size_t((q.j + 2) % 3)] == now);
    }
};

// Context of flipping the quadrilateral's diagonal: [later round][outer
// edges created this round: 0, 1, 2+][length class of new vs old diagonal,
// exact integers].
BitModel& context(FlipContext& m, const TriMesh& mesh, const TriMesh::Quad& q, const RoundState& st) {
    const auto& P = mesh.vertices;
    auto len2 = [&](int32_t p, int32_t r) {
        int64_t dx = P[size_t(p)][0] - P[size_t(r)][0], dy = P[size_t(p)][1] - P[size_t(r)][1];
        return dx * dx + dy * dy;
    };
    int diff = bit_length(len2(q.a, q.d)) - bit_length(len2(q.b, q.c));  // new vs old, ~2 log2 ratio
    int lc = std::clamp(diff, -2, 2) + 2;
    return m.flag[st.round > 1 ? 1 : 0][std::min(st.created_sides(q), 2)][lc];
}

// Visits one round: for each edge it visits (sorted) that still exists and
// can be flipped, asks decide(quad, state) -> flag and flips when the flag
// is set. Returns the flips made, SIZE_MAX if decide reports corruption.
template <class Decide>
size_t run_round(TriMesh& cur, RoundState& st, Decide&& decide) {
    const bool every_edge = st.visit == FlipVisit::AllEdges || st.round == 0;
    ++st.round;
    size_t flips = 0;
    auto visit = [&](int t, int i) {
        TriMesh::Quad q;
        if (!cur.quad(t, i, q) || !cur.is_strictly_convex(q)) return true;
        const int flag = decide(q, st);
        if (flag < 0) return false;
        if (flag) {
            cur.flip(t, i, st.created, st.stamp());
            if (st.visit == FlipVisit::ChangedEdges) {
                // The new triangles' edges: the quadrilateral's four sides
                // (their opposite triangle changes) and the new diagonal,
                // each with where it is now.
                for (int tri : {t, q.u})
                    for (int k = 0; k < 3; ++k) {
                        const auto& T = cur.tris[size_t(tri)];
                        st.changed.push_back({pair_key(T[size_t((k + 1) % 3)], T[size_t((k + 2) % 3)]),
                                              int32_t(3 * tri + k)});
                    }
            }
            ++flips;
        }
        return true;
    };
    if (every_edge) {
        st.changed.clear();
        cur.list_interior_edges(st.edges);
        for (const auto& e : st.edges) {
            int t, i;
            if (cur.find_listed_edge(e, st.on_border, t, i) && !visit(t, i)) return SIZE_MAX;
        }
    } else {
        st.visiting.swap(st.changed);
        st.changed.clear();
        // (a, b) order, as the full listing; the hint is only a hint, so
        // which of a key's entries survives does not matter.
        auto by_key = [](const RoundState::Changed& x, const RoundState::Changed& y) { return x.key < y.key; };
        std::sort(st.visiting.begin(), st.visiting.end(), by_key);
        st.visiting.erase(std::unique(st.visiting.begin(), st.visiting.end(),
                                      [](const RoundState::Changed& x, const RoundState::Changed& y) {
                                          return x.key == y.key;
                                      }),
                          st.visiting.end());
        for (const auto& c : st.visiting) {
            const TriMesh::ListedEdge e{int32_t(c.key >> 32), int32_t(c.key & 0xffffffffu), c.he};
            int t, i;
            if (cur.find_listed_edge(e, st.on_border, t, i) && !visit(t, i)) return SIZE_MAX;
        }
    }
    return flips;
}
}  // namespace

namespace {
// How many edges of `target` the segment (a, d) between two of its
// vertices crosses (a vertex on it counts as one), by walking the
// triangulation from a. Every segment that is not an edge of a
// triangulation crosses one of its edges or meets a vertex, so this is 0
// only for its edges; a flip that lowers it is a step towards the target.
class TargetWalk {
public:
    explicit TargetWalk(const TriMesh& t) : t_(t), first_(t.vertices.size() + 1, 0) {
        for (const auto& T : t.tris)
            for (int32_t v : T) ++first_[size_t(v) + 1];
        for (size_t v = 1; v < first_.size(); ++v) first_[v] += first_[v - 1];
        around_.resize(first_.back());
        std::vector<uint32_t> fill(first_.begin(), first_.end() - 1);
        for (size_t k = 0; k < t.tris.size(); ++k)
            for (int32_t v : t.tris[k]) around_[fill[size_t(v)]++] = int32_t(k);
    }

    int crossings(int32_t a, int32_t d) const {
        const auto& P = t_.vertices;
        int count = 0;
        for (int guard = 0; guard < kMaxWalk; ++guard) {
            if (a == d) return count;
            // The triangle at a whose corner holds the direction to d.
            int32_t tri = -1, right = -1, left = -1;
            for (uint32_t k = first_[size_t(a)]; k < first_[size_t(a) + 1] && tri < 0; ++k) {
                const auto& T = t_.tris[size_t(around_[k])];
                int c = 0;
                while (T[size_t(c)] != a) ++c;
                const int32_t b = T[size_t((c + 1) % 3)], e = T[size_t((c + 2) % 3)];
                const int64_t ob = orient(P[size_t(a)], P[size_t(d)], P[size_t(b)]);
                const int64_t oe = orient(P[size_t(a)], P[size_t(d)], P[size_t(e)]);
                if (ob == 0 && along(a, b, d)) { tri = -2; right = b; break; }
                if (oe == 0 && along(a, e, d)) { tri = -2; right = e; break; }
                if (ob < 0 && oe > 0) tri = around_[k], right = b, left = e;
            }
            if (tri == -2) {  // through vertex `right`, or ending there
                if (right != d) ++count;
                a = right;
                continue;
            }
            if (tri < 0) return kMaxWalk;  // (not a triangulation of a convex domain)
            // Across the edges the segment cuts, until it meets a vertex.
            for (; guard < kMaxWalk; ++guard) {
                ++count;
                int i = 0;
                const auto& T = t_.tris[size_t(tri)];
                while (T[size_t(i)] == right || T[size_t(i)] == left) ++i;
                const int32_t u = t_.nbr[size_t(tri)][size_t(i)];
                if (u < 0) return kMaxWalk;
                const auto& U = t_.tris[size_t(u)];
                int j = 0;
                while (U[size_t(j)] == right || U[size_t(j)] == left) ++j;
                const int32_t e = U[size_t(j)];
                if (e == d) return count;
                const int64_t o = orient(P[size_t(a)], P[size_t(d)], P[size_t(e)]);
                if (o == 0) { ++count; a = e; break; }
                (o > 0 ? left : right) = e;
                tri = u;
            }
        }
        return kMaxWalk;
    }

private:
    static constexpr int kMaxWalk = 1 << 20;
    // Is b on the ray from a through d (given collinear)?
    bool along(int32_t a, int32_t b, int32_t d) const {
        const auto& P = t_.vertices;
        return int64_t(P[size_t(b)][0] - P[size_t(a)][0]) * (P[size_t(d)][0] - P[size_t(a)][0]) +
                   int64_t(P[size_t(b)][1] - P[size_t(a)][1]) * (P[size_t(d)][1] - P[size_t(a)][1]) > 0;
    }
    const TriMesh& t_;
    std::vector<uint32_t> first_;  // CSR: the triangles at each vertex
    std::vector<int32_t> around_;
};
}  // namespace

size_t plan_flip_rounds(TriMesh& cur, const TriMesh& target, FlipRounds& rounds, FlipVisit visit, bool through) {
    EdgeSet want;  // (open addressing: a node-based set was most of the planning's time)
    for (const auto& T : target.tris)
        for (int k = 0; k < 3; ++k) want.insert(pair_key(T[size_t(k)], T[size_t((k + 1) % 3)]));
    rounds.clear();
    size_t total = 0;
    RoundState st(cur, visit);
    std::unique_ptr<TargetWalk> walk;  // made when first needed
    for (int r = 0; r < kMaxRounds; ++r) {
        std::vector<uint8_t> flags;
        size_t n = run_round(cur, st, [&](const TriMesh::Quad& q, const RoundState&) {
            int flag = 0;
            if (want.count(pair_key(q.b, q.c)) == 0) {
                // Onto a target edge; else onto a diagonal that crosses fewer
                // of them (a target edge that a flip cannot make at once,
                // as a constrained triangulation's segments need).
                flag = want.count(pair_key(q.a, q.d)) != 0;
                if (!flag && through) {
                    if (!walk) walk = std::make_unique<TargetWalk>(target);
                    flag = walk->crossings(q.a, q.d) < walk->crossings(q.b, q.c);
                }
            }
            flags.push_back(uint8_t(flag));
            return flag;
        });
        if (n == 0) break;
        rounds.push_back(std::move(flags));
        total += n;
    }
    return total;
}

bool encode_flip_rounds(RangeEncoder& rc, TriMesh& cur, const FlipRounds& rounds, FlipVisit visit) {
    UIntModel round_count;
    encode_uint(rc, round_count, uint32_t(rounds.size()));
    FlipContext m;
    RoundState st(cur, visit);
    for (size_t r = 0; r < rounds.size(); ++r) {
        size_t k = 0;
        bool ok = true;
        run_round(cur, st, [&](const TriMesh::Quad& q, const RoundState& state) {
            if (k >= rounds[r].size()) { ok = false; return 0; }
            int flag = rounds[r][k++];
            rc.encode(context(m, cur, q, state), flag);
            return flag;
        });
        if (!ok || k != rounds[r].size()) return false;
    }
    return true;
}

bool decode_flip_rounds(RangeDecoder& rc, TriMesh& cur, size_t max_flips, size_t& flips, FlipVisit visit) {
    UIntModel round_count;
    uint32_t R;
    if (!decode_uint(rc, round_count, R) || R > uint32_t(kMaxRounds)) return false;
    FlipContext m;
    RoundState st(cur, visit);
    flips = 0;
    for (uint32_t r = 0; r < R; ++r) {
        size_t n = run_round(cur, st, [&](const TriMesh::Quad& q, const RoundState& state) {
            if (rc.overrun()) return -1;
            return rc.decode(context(m, cur, q, state));
        });
        if (n == SIZE_MAX) return false;
        flips += n;
        if (flips > max_flips) return false;
    }
    return true;
}

}  // namespace gtri
