// Vertex positions as a quadtree occupancy code: from the root square down to
// single pixels, each child of an occupied node says whether it holds a vertex
// (context: depth, child slot, occupied siblings so far, and from version 3
// the occupied neighbours of the same level; the last child of a
// node whose other children are empty is implied). The traversal order is the
// Morton (Z) order, which is also the canonical vertex order of the file.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "common/geometry.h"
#include "common/morton.h"
#include "common/position_grid.h"
#include "format/range_coder.h"

namespace gtri {

// v3 (format version 3): the occupancy of the cell's left, upper and
// upper-left neighbours of its level joins the context, and the models start
// from a density prior whose weight the encoder chooses (2 raw bits first).
// `prior` 0..3 is the weight's index, as choose_position_prior() finds it
// (the encoder keeps it per vertex set); -1: find it here.
// Version 7: `shift` >= 0 is the position lattice (position_grid.h), coded
// as 2 raw bits before the prior's; the tree then runs over the lattice's
// coarse coordinates. -1: an earlier version (no lattice, every pixel). The
// points must lie on the lattice (false otherwise).
bool encode_positions(RangeEncoder& rc, const std::vector<Point>& sorted, int w, int h, bool v3, int prior = -1,
                      int shift = -1);
int choose_position_prior(const std::vector<Point>& sorted, int w, int h, int shift = 0);
// Hears of decoded positions as they come: sink(points, n) says the first n
// are final (a consumer on another thread may read them; `points` does not
// move until the decode returns). Not every count is reported, nor the last.
using PositionSink = std::function<void(const Point* points, size_t n)>;
// Decodes exactly `count` positions, in canonical order; false if the
// stream disagrees. `shift` non-null: version 7, the lattice's shift is read
// first (into *shift).
bool decode_positions(RangeDecoder& rc, size_t count, int w, int h, bool v3, std::vector<Point>& out,
                      int* shift = nullptr, const PositionSink* sink = nullptr);

}  // namespace gtri
