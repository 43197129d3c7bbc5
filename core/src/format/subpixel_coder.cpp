#include "format/subpixel_coder.h"

namespace gtri {

std::vector<uint8_t> offset_candidates(const std::vector<Point>& vertices, const std::vector<Edge>& edges,
                                       const std::vector<uint8_t>& sharp, int gw, int gh) {
    std::vector<uint8_t> c(vertices.size(), 0);
    for (size_t i = 0; i < edges.size() && i < sharp.size(); ++i)
        if (sharp[i]) c[size_t(edges[i][0])] = c[size_t(edges[i][1])] = 1;
    for (size_t v = 0; v < vertices.size(); ++v)
        if (!offset_axis_free(vertices[v], 0, gw, gh) && !offset_axis_free(vertices[v], 1, gw, gh)) c[v] = 0;
    return c;
}

bool offset_axis_free(const Point& p, int axis, int gw, int gh) {
    const int last = axis == 0 ? gw - 1 : gh - 1;
    return p[size_t(axis)] != 0 && p[size_t(axis)] != last;
}

namespace {
struct OffsetModels {
    BitModel moved[2];
    BitModel step[2][3];  // per axis: the high bit, then the low bit by the high one
};
}  // namespace

bool encode_offsets(RangeEncoder& rc, const std::vector<Point>& vertices, const std::vector<uint8_t>& candidates,
                    int gw, int gh, const std::vector<Offset>& offsets) {
    if (!offsets.empty() && offsets.size() != vertices.size()) return false;
    OffsetModels m;
    int previous = 0;
    for (size_t v = 0; v < vertices.size(); ++v) {
        const Offset o = offsets.empty() ? Offset{0, 0} : offsets[v];
        if (!candidates[v]) {
            if (o[0] != 0 || o[1] != 0) return false;
            continue;
        }
        const int moved = (o[0] != 0 || o[1] != 0) ? 1 : 0;
        rc.encode(m.moved[previous], moved);
        previous = moved;
        if (!moved) continue;
        for (int axis = 0; axis < 2; ++axis) {
            const int s = o[size_t(axis)];
            if (!offset_axis_free(vertices[v], axis, gw, gh)) {
                if (s != 0) return false;
                continue;
            }
            if (s < kOffsetMin || s > kOffsetMax) return false;
            const int code = s - kOffsetMin, hi = code >> 1;
            rc.encode(m.step[axis][0], hi);
            rc.encode(m.step[axis][1 + hi], code & 1);
        }
    }
    return true;
}

bool decode_offsets(RangeDecoder& rc, const std::vector<Point>& vertices, const std::vector<uint8_t>& candidates,
                    int gw, int gh, std::vector<Offset>& offsets) {
    OffsetModels m;
    offsets.assign(vertices.size(), Offset{0, 0});
    int previous = 0;
    for (size_t v = 0; v < vertices.size(); ++v) {
        if (!candidates[v]) continue;
        const int moved = rc.decode(m.moved[previous]);
        previous = moved;
        if (!moved) continue;
        for (int axis = 0; axis < 2; ++axis) {
            if (!offset_axis_free(vertices[v], axis, gw, gh)) continue;
            const int hi = rc.decode(m.step[axis][0]);
            const int lo = rc.decode(m.step[axis][1 + hi]);
            offsets[v][size_t(axis)] = int8_t(kOffsetMin + (hi << 1 | lo));
        }
        if (rc.overrun()) return false;
    }
    return !rc.overrun();
}

}  // namespace gtri
