#include "format/sharp_edge_coder.h"

#include <algorithm>

namespace gtri {

namespace {
struct SharpModels {
    BitModel flag[9];
    std::vector<uint8_t> touching;  // per vertex: sharp edges coded so far (capped at 2)
    explicit SharpModels(size_t n) : touching(n, 0) {}
    int context(const Edge& e) const { return 3 * touching[size_t(e[0])] + touching[size_t(e[1])]; }
    void update(const Edge& e) {
        for (int32_t v : e) touching[size_t(v)] = uint8_t(std::min(2, touching[size_t(v)] + 1));
    }
};
}  // namespace

void encode_sharp_flags(RangeEncoder& rc, const std::vector<Edge>& edges, size_t vertices,
                        const std::vector<uint8_t>& sharp) {
    SharpModels m(vertices);
    for (size_t i = 0; i < edges.size(); ++i) {
        const int bit = sharp[i] ? 1 : 0;
        rc.encode(m.flag[m.context(edges[i])], bit);
        if (bit) m.update(edges[i]);
    }
}

bool decode_sharp_flags(RangeDecoder& rc, const std::vector<Edge>& edges, size_t vertices,
                        std::vector<uint8_t>& sharp) {
    SharpModels m(vertices);
    sharp.assign(edges.size(), 0);
    for (size_t i = 0; i < edges.size(); ++i) {
        const int bit = rc.decode(m.flag[m.context(edges[i])]);
        if (rc.overrun()) return false;
        sharp[i] = uint8_t(bit);
        if (bit) m.update(edges[i]);
    }
    return true;
}

}  // namespace gtri
