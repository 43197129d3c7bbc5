#include "flip_coder.h"

#include <algorithm>

namespace gtri {

bool encode_flips(RangeEncoder& rc, TriMesh& mesh, const std::vector<std::array<int32_t, 2>>& flips) {
    FlipModels m;
    std::vector<int32_t> nb;
    int32_t prev_a = 0;
    uint32_t prev_rank = 0;
    for (const auto& e : flips) {
        int32_t a = std::min(e[0], e[1]), b = std::max(e[0], e[1]);
        mesh.neighbors(a, nb);
        auto it = std::find(nb.begin(), nb.end(), b);
        int t, i;
        if (it == nb.end() || !mesh.find_edge(a, b, t, i) || !mesh.can_flip(t, i)) return false;
        uint32_t rank = uint32_t(it - nb.begin());
        encode_sint(rc, m.vertex_step, a - prev_a);
        encode_uint(rc, m.rank[prev_rank != 0], rank);
        mesh.flip(t, i);
        prev_a = a;
        prev_rank = rank;
    }
    return true;
}

bool decode_flips(RangeDecoder& rc, TriMesh& mesh, size_t count) {
    FlipModels m;
    std::vector<int32_t> nb;
    int32_t prev_a = 0;
    uint32_t prev_rank = 0;
    const int64_t nv = int64_t(mesh.vertices.size());
    for (size_t k = 0; k < count; ++k) {
        int32_t step;
        uint32_t rank;
        if (!decode_sint(rc, m.vertex_step, step) || !decode_uint(rc, m.rank[prev_rank != 0], rank)) return false;
        if (rc.overrun()) return false;
        int64_t a = int64_t(prev_a) + step;
        if (a < 0 || a >= nv) return false;
        mesh.neighbors(int(a), nb);
        if (rank >= nb.size()) return false;
        int32_t b = nb[rank];
        int t, i;
        if (b <= a || !mesh.find_edge(int(a), b, t, i) || !mesh.can_flip(t, i)) return false;
        mesh.flip(t, i);
        prev_a = int32_t(a);
        prev_rank = rank;
    }
    return true;
}

}  // namespace gtri
