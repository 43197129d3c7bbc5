// The sub-pixel offsets of format version 9 (antialias.h): after the sharp
// flags, for each vertex that ends a sharp edge and is not an image corner,
// in vertex order, one bit (moved or not; its model chosen by whether the
// previous such vertex moved), and for a moved one its offset along each
// axis it may move on (a vertex on the left or right border keeps its x, on
// the top or bottom its y): the step -1 ... 2 as two bits, a small binary
// tree of models per axis.
#pragma once
#include <cstdint>
#include <vector>

#include "format/antialias.h"
#include "format/range_coder.h"
#include "format/wedges.h"

namespace gtri {

// The vertices that may carry an offset: ending a sharp edge, not a corner
// of the gw x gh grid. Per vertex 1 / 0.
std::vector<uint8_t> offset_candidates(const std::vector<Point>& vertices, const std::vector<Edge>& edges,
                                       const std::vector<uint8_t>& sharp, int gw, int gh);
// Whether vertex p may move along x (axis 0) or y (axis 1).
bool offset_axis_free(const Point& p, int axis, int gw, int gh);

// `offsets`: one per vertex (zero where none), or empty for none at all.
// False if a non-candidate carries one or one is out of range.
bool encode_offsets(RangeEncoder& rc, const std::vector<Point>& vertices, const std::vector<uint8_t>& candidates,
                    int gw, int gh, const std::vector<Offset>& offsets);
bool decode_offsets(RangeDecoder& rc, const std::vector<Point>& vertices, const std::vector<uint8_t>& candidates,
                    int gw, int gh, std::vector<Offset>& offsets);

}  // namespace gtri
